"""The agent's side of the drilling task, apart from Gymnasium: what an action asks for
(``actions``, and how long it holds), what the agent observes (``observation``), what a step earns
(``reward``), what an episode starts from (``episode_start``) and what ``info`` reports (``info``).
``drill_env.env`` composes them into the environment, as dm_control's ``Task`` keeps these apart
from its ``Environment``.
"""
