"""The Khepera's sensor models: where the 8 sensors sit, the IR response curve, the light model.

Both curves are plain functions of a distance (and, for light, an angle) so that the tests
and `spec/khepera.md` can check the world against the documented formulas exactly.

Sensor placement (Khepera I; x forward, y left, angles in degrees):

    index      0    1    2    3    4    5     6     7
    faces     90   45    0    0  -45  -90   180   180
    mounted   90   45   10  -10  -45  -90  -170   170   (angle of the point on the body rim)

IR proximity.  A sensor casts one ray of `IR_RANGE` mm from its point on the rim along the
direction it faces; at distance d to the first obstacle surface it reads

    ir(d) = 1023 * (1 - (d / IR_RANGE)^2)     for d < IR_RANGE, else 0

so 1023 at contact, 707 at 30 mm (the "> 700 is an obstacle within ~30 mm" of Khepera
Simulator 2.0) and 0 beyond 54 mm.

Ambient light.  KSim's lamps only reach 250 mm, but the paper's "distance to the light < 800"
needs light that is measurable across the arena, so we use a 1/d falloff (an extended source
seen by a wide-angle photodiode) with a cardioid angular sensitivity:

    light(d, c) = 500 - 450 * (LIGHT_D0 / (LIGHT_D0 + d)) * (1 + c) / 2

where d is the distance from the sensor to the lamp and c the cosine of the angle between the
sensor's direction and the direction to the lamp.  500 is darkness, 50 a sensor touching and
facing the lamp (lower is brighter, as on the real robot).  With LIGHT_D0 = 15 mm a sensor
facing the lamp reads below 450 (the program's `light_low` threshold) only within 120 mm of
it, i.e. inside the recharge area, and still differs by ~8 units between the side facing the
lamp and the side facing away at 800 mm: enough for a Braitenberg controller to steer by.
Obstacles cast no shadows (the lamp hangs above the low blocks).
"""

from __future__ import annotations

import math

IR_MAX = 1023.0
IR_RANGE = 54.0
LIGHT_DARK = 500.0
LIGHT_SPAN = 450.0
LIGHT_D0 = 15.0

SENSOR_FACING_DEG = (90.0, 45.0, 0.0, 0.0, -45.0, -90.0, 180.0, 180.0)
SENSOR_MOUNT_DEG = (90.0, 45.0, 10.0, -10.0, -45.0, -90.0, -170.0, 170.0)


def ir_response(distance: float) -> float:
    """IR proximity reading for an obstacle surface ``distance`` mm in front of the sensor."""
    if distance >= IR_RANGE:
        return 0.0
    if distance <= 0.0:
        return IR_MAX
    ratio = distance / IR_RANGE
    return IR_MAX * (1.0 - ratio * ratio)


def light_response(distance: float, cosine: float) -> float:
    """Ambient light reading of a sensor ``distance`` mm from the lamp whose direction makes
    an angle with cosine ``cosine`` with the lamp direction (500 dark .. 50 at the lamp)."""
    return LIGHT_DARK - LIGHT_SPAN * (LIGHT_D0 / (LIGHT_D0 + distance)) * (1.0 + cosine) * 0.5


def sensor_frames(radius: float) -> tuple[tuple[float, float, float, float], ...]:
    """Each sensor's (mount x, mount y, facing cos, facing sin) in the robot's own frame."""
    frames = []
    for mount, facing in zip(SENSOR_MOUNT_DEG, SENSOR_FACING_DEG):
        m, f = math.radians(mount), math.radians(facing)
        frames.append((radius * math.cos(m), radius * math.sin(m), math.cos(f), math.sin(f)))
    return tuple(frames)
