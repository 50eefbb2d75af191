"""TM4C123GH6PM register models for firmware-in-the-loop emulation (see ../README.md)."""
