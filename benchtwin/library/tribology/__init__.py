"""Tribology: wear-scar geometry, fuel viscosity, boundary friction and the wear criterion.

The laws behind the virtual qualification of a fuel's anti-wear properties
(method paper, sec. 1.3): a lab ball-on-plane test and a plunger pair in
service are made similar through the volumetric-wear criterion.
"""

from .criterion import (CriterionParameters, Materials, criterion_for_depth,  # noqa: F401
                        log_criterion_gradient, volumetric_wear_criterion)
from .friction import boundary_friction, sommerfeld_number  # noqa: F401
from .geometry import (BallOnPlane, CylinderOnPlane, Scar, four_ball_contact,  # noqa: F401
                       scar_from_diameters)
from .viscosity import ModifiedAndrade  # noqa: F401

__all__ = ["BallOnPlane", "CylinderOnPlane", "Scar", "scar_from_diameters", "four_ball_contact",
           "ModifiedAndrade", "sommerfeld_number", "boundary_friction", "Materials",
           "CriterionParameters", "volumetric_wear_criterion", "criterion_for_depth",
           "log_criterion_gradient"]
