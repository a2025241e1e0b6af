"""The tool's state as the tick leaves it, and the model ids the tick reads it from.

The compiled tick writes the tool's pose, twists and wrenches into one packed vector, at the
offsets below; the cell's read-outs copy from it and the operator's ``ToolState`` holds views into
it. One array rather than one per quantity because each argument of the compiled call costs
dispatch time every tick; offsets here rather than in the tick because the kernels that fill it
(``drill_env.sim.robot``'s kinematics) and the classes that read it sit below and beside the tick.
"""

from __future__ import annotations

import mujoco
import numpy as np

# Offsets in the ``state`` vector the tick writes (all world axes).
TIP_POSITION = slice(0, 3)
TIP_TWIST = slice(3, 9)
HANDLE_POSITION = slice(9, 12)
HANDLE_TWIST = slice(12, 18)
INTERACTION_WRENCH = slice(18, 24)
HUMAN_WRENCH = slice(24, 30)
REFERENCE_TWIST = slice(30, 36)
CONTACT_FORCE = slice(36, 39)
PENETRATION = 39
MANIPULABILITY = 40
APPLIED_HAND_WRENCH = slice(41, 47)
TIP_AXIS = slice(47, 50)
STATE_SIZE = 50

# Order of ``indices``: the MuJoCo ids of the tool's sites and bodies the tick reads.
TIP_SITE, HANDLE_SITE, INTERACTION_SITE, HUMAN_SITE, DRILL_BODY, HANDLE_BODY = range(6)


def model_ids(model: mujoco.MjModel) -> np.ndarray:
    """The ids the tick reads, in the order of ``indices``, from the cell's names for them."""
    return np.array(
        [
            model.site("drill_tip").id,
            model.site("handle").id,
            model.site("interaction_ft").id,
            model.site("human_ft").id,
            model.body("drill").id,
            model.body("handle_body").id,
        ],
        dtype=np.int64,
    )
