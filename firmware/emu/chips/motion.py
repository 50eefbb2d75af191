"""The board's deterministic motion: every sensor value is a known function of the time of the
sample that measured it (the sample index times the sensor's own period), so the stream can be
checked against the model to the LSB while the board moves. A small dither that depends only on
the sample index keeps consecutive samples distinct even where the motion is slow.
"""
import math

TAU = 2 * math.pi


def dither(k, axis):
    """-2..2 counts, a fixed function of the sample index and the axis."""
    return ((k * 2654435761 + axis * 40503) >> 13) % 5 - 2


def gyro_dps(t):
    """Rotation rate, deg/s (within every gyro range, +-250 deg/s the narrowest)."""
    return (120 * math.sin(TAU * 0.5 * t),
            80 * math.sin(TAU * 0.8 * t + 0.5),
            200 * math.sin(TAU * 0.25 * t + 1.0))


def accel_g(t):
    """Specific force, g (within every accelerometer range, +-2 g the narrowest)."""
    return (0.5 * math.sin(TAU * 0.6 * t),
            0.4 * math.cos(TAU * 0.9 * t),
            1.0 + 0.3 * math.sin(TAU * 0.35 * t))


def temp_c(t):
    """MPU-9250 die temperature, degC."""
    return 25.0 + 2.0 * math.sin(TAU * 0.05 * t)


def field_ut(t):
    """Magnetic flux density in the AK8963's axes, uT."""
    return (30 * math.cos(TAU * 0.2 * t),
            25 * math.sin(TAU * 0.2 * t),
            -40 + 5 * math.sin(TAU * 0.1 * t))


def clip16(v):
    return max(-32768, min(32767, int(round(v))))
