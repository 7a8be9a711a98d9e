# pool45, the paper's 45-plan pool: pool30's 30 plans, in pool30's order, then this
# folder's 15 (extra_*.plan, sorted by file name). docs/plan-language.md, "Pool manifests".
include: [../pool30]
