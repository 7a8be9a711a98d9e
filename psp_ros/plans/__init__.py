"""The plan language of Policy Search Planning (Ma & Cameron 2008, Fig. 2). No ROS.

Text -> ``sexpr`` (tokens, S-expressions) -> ``parser`` (typed, checked AST in
``nodes``) -> ``eval`` (closures over a state in our team's frame) and ``features``
(the three per-plan features). ``loader`` reads files and pools, ``printer`` writes
plans back, ``cli`` adds ``psp-ros plans check|show``. The language is documented in
docs/plan-language.md; every load-time problem is a :class:`PlanError`.
"""

from psp_ros.plans.errors import PlanError, PlanPoolError, SourceLoc
from psp_ros.plans.eval import (
    CompiledPlan,
    EvalContext,
    ResolvedAction,
    active_plans,
    compile_condition,
    compile_number,
    compile_plan,
    compile_point,
    compile_region,
    map_roles,
)
from psp_ros.plans.features import FEATURE_NAMES, ball_path, features_of, plan_features
from psp_ros.plans.loader import PlanPool, load_plan_file, load_pool
from psp_ros.plans.nodes import Action, ActionKind, Plan, RoleMapping, Stage
from psp_ros.plans.parser import parse_plans
from psp_ros.plans.printer import describe_plan, format_plan

__all__ = [
    "FEATURE_NAMES",
    "Action",
    "ActionKind",
    "CompiledPlan",
    "EvalContext",
    "Plan",
    "PlanError",
    "PlanPool",
    "PlanPoolError",
    "ResolvedAction",
    "RoleMapping",
    "SourceLoc",
    "Stage",
    "active_plans",
    "ball_path",
    "compile_condition",
    "compile_number",
    "compile_plan",
    "compile_point",
    "compile_region",
    "describe_plan",
    "features_of",
    "format_plan",
    "load_plan_file",
    "load_pool",
    "map_roles",
    "parse_plans",
    "plan_features",
]
