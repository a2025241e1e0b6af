"""The agent's side of the drilling task, apart from Gymnasium: what an action asks for
(``actions``), what the agent observes (``observation``), what a step earns (``reward``) and what an
episode starts from (``episode_start``). ``drill_env.env`` composes them into the environment, as
dm_control's ``Task`` keeps these apart from its ``Environment``.
"""
