"""Evaluation of the rover's cores against the simulator's ground truth (imports sim; no rclpy)."""


def rounded(x, digits: int = 4):
    """Every float of a JSON tree (dicts and lists) rounded to `digits` decimals: the result files of the
    eval scripts, whose per-frame series are most of each file."""
    if isinstance(x, float):
        return round(x, digits)
    if isinstance(x, dict):
        return {k: rounded(v, digits) for k, v in x.items()}
    if isinstance(x, list):
        return [rounded(v, digits) for v in x]
    return x
