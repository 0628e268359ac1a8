"""fishmj: robotic-fish target following and leader-follower schooling, after the PDDPG paper.

Models (analytic eqs 2-7 and MuJoCo fish), dm_control tasks, controllers (PDDPG, NMPC, LOS)
and the studies of Sec. 4.
"""

from fishmj.dynamics import derivative, rk4_step
from fishmj.params import TABLE1, FishParams

__version__ = "0.1.0"
__all__ = ["TABLE1", "FishParams", "derivative", "rk4_step"]
