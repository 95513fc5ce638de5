"""Parts of the planner benchmark (issue 7): instance families, baselines, the POUCT adapter."""
