"""Campaigns: the plan of a campaign file, its tasks on many workers, and its index page.

============================  ======================================================================================
module                        what it is
============================  ======================================================================================
`tunnel.campaign.batch`       Campaigns run: the tasks of a campaign on many workers, with the skip rule.
`tunnel.campaign.config`      Campaign files: which specimens, rigs and grids a batch runs, and what it compares
                              against.
`tunnel.campaign.index_page`  The campaign's ``index.html``: every run with its HDF5 and PNG links, damping overlays
                              across specimens, and comparisons with tunnel data (figure and RMS table per
                              ``[[compare]]``).
`tunnel.campaign.plan`        Campaign files: validation, the data model and the plan (specimens x rigs x parameter
                              grids).
============================  ======================================================================================
"""

#: Each public name and the module that defines it (imported on first use).
from tunnel.lazy import exports

_EXPORTS = {
    "run_task": "tunnel.campaign.batch",
    "stored_task_id": "tunnel.campaign.batch",
    "check_done": "tunnel.campaign.batch",
    "execute": "tunnel.campaign.batch",
    "Name": "tunnel.campaign.config",
    "Names": "tunnel.campaign.config",
    "GRID": "tunnel.campaign.config",
    "CampaignRun": "tunnel.campaign.config",
    "CampaignCompare": "tunnel.campaign.config",
    "CampaignFile": "tunnel.campaign.config",
    "grid_points": "tunnel.campaign.config",
    "write_index": "tunnel.campaign.index_page",
    "KINDS": "tunnel.campaign.plan",
    "SOLVER_KEYS": "tunnel.campaign.plan",
    "Campaign": "tunnel.campaign.plan",
    "RunSpec": "tunnel.campaign.plan",
    "CompareSpec": "tunnel.campaign.plan",
    "Task": "tunnel.campaign.plan",
    "TaskResult": "tunnel.campaign.plan",
    "load_campaign": "tunnel.campaign.plan",
    "task_id": "tunnel.campaign.plan",
    "code_fingerprint": "tunnel.campaign.plan",
    "task_outputs": "tunnel.campaign.plan",
}

__all__ = list(_EXPORTS)


__getattr__ = exports(__name__, _EXPORTS)
