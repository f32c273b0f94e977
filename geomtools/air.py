"""The air of the published study, shared by the torque models and the CFD cases."""

__all__ = ["RHO_AIR_KG_PER_M3"]

#: Air density of the published study, kg/m^3 (sea level, 15 C).
RHO_AIR_KG_PER_M3 = 1.225
