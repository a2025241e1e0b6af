"""The tool's state as the tick leaves it, and the model ids the tick reads it from.

The compiled tick writes the tool's pose, twists and wrenches into one packed vector, in the
layout below; the cell's read-outs copy from it and the operator's ``ToolState`` holds views into
it. One array rather than one per quantity because each argument of the compiled call costs
dispatch time every tick; the layout here rather than in the tick because the kernels that fill it
(``drill_env.sim.robot``'s kinematics) and the classes that read it sit below and beside the tick.
"""

from __future__ import annotations

import mujoco
import numpy as np

from drill_env.sim.layout import Layout

STATE = Layout(
    "tool state",
    ("tip_position", 3),
    ("tip_twist", 6),
    ("handle_position", 3),
    ("handle_twist", 6),
    ("interaction_wrench", 6),
    ("human_wrench", 6),
    ("reference_twist", 6),
    ("contact_force", 3),
    "penetration",
    "manipulability",
    ("applied_hand_wrench", 6),
    ("tip_axis", 3),
)
"""The ``state`` vector the tick writes (all world axes)."""
TIP_POSITION = STATE.part("tip_position")
TIP_TWIST = STATE.part("tip_twist")
HANDLE_POSITION = STATE.part("handle_position")
HANDLE_TWIST = STATE.part("handle_twist")
INTERACTION_WRENCH = STATE.part("interaction_wrench")
HUMAN_WRENCH = STATE.part("human_wrench")
REFERENCE_TWIST = STATE.part("reference_twist")
CONTACT_FORCE = STATE.part("contact_force")
PENETRATION = STATE.index("penetration")
MANIPULABILITY = STATE.index("manipulability")
APPLIED_HAND_WRENCH = STATE.part("applied_hand_wrench")
TIP_AXIS = STATE.part("tip_axis")
STATE_SIZE = STATE.size

MODEL_IDS = Layout(
    "model ids", "tip_site", "handle_site", "interaction_site", "human_site", "drill_body", "handle_body"
)
"""Order of ``indices``: the MuJoCo ids of the tool's sites and bodies the tick reads."""
TIP_SITE = MODEL_IDS.index("tip_site")
HANDLE_SITE = MODEL_IDS.index("handle_site")
INTERACTION_SITE = MODEL_IDS.index("interaction_site")
HUMAN_SITE = MODEL_IDS.index("human_site")
DRILL_BODY = MODEL_IDS.index("drill_body")
HANDLE_BODY = MODEL_IDS.index("handle_body")


def model_ids(model: mujoco.MjModel) -> np.ndarray:
    """The ids the tick reads, in the order of ``indices``, from the cell's names for them."""
    ids = np.empty(MODEL_IDS.size, dtype=np.int64)
    ids[TIP_SITE] = model.site("drill_tip").id
    ids[HANDLE_SITE] = model.site("handle").id
    ids[INTERACTION_SITE] = model.site("interaction_ft").id
    ids[HUMAN_SITE] = model.site("human_ft").id
    ids[DRILL_BODY] = model.body("drill").id
    ids[HANDLE_BODY] = model.body("handle_body").id
    return ids
