"""Unit conversions, used only at the JSBSim and MAVLink boundaries.

Inside the package everything is SI (m, s, kg, rad, N).  JSBSim speaks feet,
slugs, pounds and knots; these constants are the only place that knows it.
"""

from __future__ import annotations

import math

M_PER_FT = 0.3048
FT_PER_M = 1.0 / M_PER_FT
MPS_PER_KT = 1852.0 / 3600.0
KT_PER_MPS = 1.0 / MPS_PER_KT
N_PER_LBF = 4.4482216152605
KG_PER_LB = 0.45359237
KG_PER_SLUG = 14.59390293720636
KG_M3_PER_SLUG_FT3 = KG_PER_SLUG / M_PER_FT**3
PA_PER_PSF = N_PER_LBF / M_PER_FT**2
NM_PER_LBFFT = N_PER_LBF * M_PER_FT
RAD_PER_DEG = math.pi / 180.0
DEG_PER_RAD = 180.0 / math.pi
