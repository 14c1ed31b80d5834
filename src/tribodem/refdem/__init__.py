"""Reference DEM: an independent pure-numpy implementation of tribodem's model.

Multi-sphere rigid bodies with the polyhedron's mass properties, Hertz-Mindlin
contacts with LIGGGHTS 3.8's damping and history, rotating triangle-mesh
walls and the condenser charge model of docs/model.md#condenser-model (docs/refdem.md).
"""

from tribodem.refdem.engine import Simulation
from tribodem.refdem.scene import (
    BodyTemplate,
    ChargeModel,
    Material,
    Scene,
    WallMesh,
    body_template,
    orientation_from_template_frame,
)

__all__ = [
    "BodyTemplate",
    "ChargeModel",
    "Material",
    "Scene",
    "Simulation",
    "WallMesh",
    "body_template",
    "orientation_from_template_frame",
]
