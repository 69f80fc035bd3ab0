"""What a person or a program reads: the files a run writes (:mod:`.files`, atomic and locked;
:mod:`.writers`), the terminal summary and plan.json's layout (:mod:`.summary`), the plots
(:mod:`.plots`) and the self-contained 3-D view (:mod:`.view3d`, :mod:`.view_plan`). Each reads
results and knows nothing of how they were made. :func:`planner.save_plan` writes what ``ftplan
plan`` writes; :func:`planner.summary` is the terminal summary (not handed on here: ``summary`` is
this package's module of that name).

Names are handed on lazily: importing this package imports none of its modules.
"""

from typing import TYPE_CHECKING

from robot.core.faces import lazy_face

if TYPE_CHECKING:
    from .files import OutputDir, read_csv, read_plan
    from .summary import plan_dict
    from .view_plan import view_of_dir, view_of_result
    from .writers import save_plan, write_plan, write_sweep, write_workspace

__all__ = [
    'OutputDir', 'plan_dict', 'read_csv', 'read_plan', 'view_of_dir', 'view_of_result',
    'save_plan', 'write_plan', 'write_sweep', 'write_workspace',
]
__getattr__, __dir__ = lazy_face(__name__, {
    "OutputDir": ".files",
    "read_plan": ".files",
    "read_csv": ".files",
    "save_plan": ".writers",
    "write_plan": ".writers",
    "write_sweep": ".writers",
    "write_workspace": ".writers",
    "plan_dict": ".summary",
    "view_of_result": ".view_plan",
    "view_of_dir": ".view_plan",
})
