from ._lbmpc import *
from ._lbmpc import quadrotor as quadrotor
