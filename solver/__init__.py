"""dambreak-sph: a Numba 2-D weakly compressible SPH solver for the dam break (Jančík, eqs. 1-13)."""

__version__ = "0.1.0"
