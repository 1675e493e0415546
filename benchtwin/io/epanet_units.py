"""EPANET's unit systems, and factors from a file's units to SI.

EPANET converts every input to feet and cubic feet per second with its own
rounded constants (``448.831`` gpm per cfs, ``0.4333`` psi per foot of
water, ...) and solves there. To reproduce its answers, flows are brought
to SI through the same constants, ``Q [m3/s] = Q_file / X_per_cfs *
0.3048^3``; for AFD, the worst case, this differs from an exact conversion
by 1.2e-4. Lengths and heads convert exactly (1 ft = 0.3048 m).

Reference: EPANET 2.2 source, ``types.h`` (unit constants) and
``input1.c:initunits``.
"""

FT = 0.3048
CFS = FT ** 3  # m3/s in one cubic foot per second

#: flow units per cfs, as EPANET rounds them
PER_CFS = {"CFS": 1.0, "GPM": 448.831, "MGD": 0.64632, "IMGD": 0.5382, "AFD": 1.9837,
           "LPS": 28.317, "LPM": 1699.0, "MLD": 2.4466, "CMH": 101.94, "CMD": 2446.6}
SI_FLOW_UNITS = ("LPS", "LPM", "MLD", "CMH", "CMD")
PSI_PER_FT = 0.4333
KPA_PER_PSI = 6.895
KW_PER_HP = 0.7457

#: EPANET's water: g = 32.2 ft/s2, and the specific weight implied by its
#: constant-power pump law h = 8.814 hp / cfs (62.4 lbf/ft3)
G = 32.2 * FT
RHO_G = 1000.0 * KW_PER_HP / (FT * 8.814 * CFS)
#: kinematic viscosity of water at 20 C, EPANET's 1.1e-5 ft2/s
NU = 1.1e-5 * FT ** 2


class Units:
    """Factors from the units of one ``.inp`` file to SI.

    Parameters
    ----------
    flow : str, one of ``PER_CFS``
    pressure : 'PSI', 'KPA' or 'METERS' (US files always use PSI)
    specific_gravity : float, fluid density relative to water (pressure to head)
    """

    def __init__(self, flow="GPM", pressure=None, specific_gravity=1.0):
        self.flow_units = flow
        self.si = flow in SI_FLOW_UNITS
        if not self.si:
            pressure = "PSI"
        elif pressure in (None, "PSI"):
            pressure = "METERS"
        self.pressure_units = pressure
        self.flow = CFS / PER_CFS[flow]                  # m3/s per file flow unit
        self.length = 1.0 if self.si else FT             # m per file length/elevation/head
        self.diameter = 1e-3 if self.si else 0.0254      # m per mm or inch
        self.roughness_dw = 1e-3 if self.si else 1e-3 * FT  # m per mm or millifoot
        if pressure == "PSI":
            ft_per_unit = 1.0 / (PSI_PER_FT * specific_gravity)
        elif pressure == "KPA":
            ft_per_unit = 1.0 / (KPA_PER_PSI * PSI_PER_FT * specific_gravity)
        else:
            ft_per_unit = 1.0 / (FT * specific_gravity)
        self.pressure = ft_per_unit * FT                 # m of head per file pressure unit
        self.power = 1000.0 if self.si else 1000.0 * KW_PER_HP  # W per kW or hp
        self.volume = self.length ** 3
        # a viscosity below 1e-3 is absolute (ft2/s or m2/s), above it a multiple of water's
        self.viscosity = 1.0 if self.si else FT ** 2
