"""I2C chip models of the CJMCU-10DOF: MPU-9250, AK8963, BMP280 (see ../README.md)."""
