"""The rigs: the one step loop, the prescribed motions, the runners of the static and oscillation rigs, the branch map.

==========================  ======================================================================================
module                      what it is
==========================  ======================================================================================
`tunnel.rigs.branches`      Every static branch: the distinct steady solutions at each angle, and their stability.
`tunnel.rigs.initial_wake`  The lattice and the steady initial wake of a specimen, in body axes (paper Figs.
`tunnel.rigs.march`         The one step loop: a motion, stepped in time over `tunnel.aero.step.advance`.
`tunnel.rigs.motions`       Rigs: prescribed motions, the pose of every case against time.
`tunnel.rigs.runs`          Rig runners: a specimen and rig parameters in, a `RunRecord` out.
==========================  ======================================================================================
"""

from tunnel.rigs.branches import (
    branch_links,
    map_angles,
    map_branches,
    nearest_branches,
    record_nearest_branches,
    stability,
)
from tunnel.rigs.initial_wake import initial_wake_rows
from tunnel.rigs.march import History, HistoryRecorder, Motion, Prescribed, Sweep, steady_solve
from tunnel.rigs.motions import FixedAttitude, PitchOscillation, RollOscillation, flight_pose
from tunnel.rigs.runs import (
    OscillationParameters,
    StaticParameters,
    case_record,
    options_dict,
    panel_geometry,
    panel_histories,
    pose_state,
    record_notes,
    run_oscillation,
    run_record,
    run_static,
    unit_labels,
)

__all__ = [
    "stability",
    "map_branches",
    "branch_links",
    "nearest_branches",
    "map_angles",
    "record_nearest_branches",
    "initial_wake_rows",
    "History",
    "HistoryRecorder",
    "Motion",
    "Prescribed",
    "Sweep",
    "steady_solve",
    "flight_pose",
    "RollOscillation",
    "PitchOscillation",
    "FixedAttitude",
    "StaticParameters",
    "OscillationParameters",
    "panel_geometry",
    "unit_labels",
    "pose_state",
    "case_record",
    "run_record",
    "panel_histories",
    "run_static",
    "record_notes",
    "options_dict",
    "run_oscillation",
]
