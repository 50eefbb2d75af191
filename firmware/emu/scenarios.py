"""The board scenarios: which chips answer where, and what happens during the run."""
from chips.ak8963 import ASA, Ak8963
from chips.bmp280 import Bmp280
from chips.mpu9250 import Mpu9250

SCENARIOS = {
    "all": "MPU-9250 at 0x68, AK8963 behind its bypass, BMP280 at 0x76",
    "no-ak8963": "no AK8963 behind the MPU-9250 (an MPU-6500-like part with the MPU-9250's WHO_AM_I)",
    "no-bmp280": "no BMP280 at 0x76 or 0x77",
    "bmp280-0x77": "BMP280 at 0x77 (SDO high): 0x76 NACKs first",
    "mpu-0x69": "MPU-9250 at 0x69 (AD0 high): 0x68 NACKs first",
    "bme280-id": "a BME280 (id 0x60) at 0x76 instead of the BMP280",
    "whoami-0x70": "the MPU answers WHO_AM_I 0x70 (not an MPU-9250)",
    "mpu-leaves": "the MPU-9250 (and the AK8963 behind it) leaves the bus at 2.0 s for 1.0 s and comes "
                  "back reset; in keep/busy modes it comes back holding SDA low for 5 SCL clocks",
    "no-data-ready": "the MPU-9250 answers but never samples: INT_STATUS never ready, FIFO never fills",
    "fast": "all sensors, for the ELF built with --features baud-921600 (921600 baud, 1 kHz)",
}

LEAVE_AT_S = 2.0
AWAY_S = 1.0
HOLD_BITS = 5


def build(machine, name, truth):
    if name not in SCENARIOS:
        raise ValueError(f"unknown scenario {name!r}: choose one of {', '.join(SCENARIOS)}")
    clock, log = machine.clock, machine.log_event
    truth["mpu9250"] = {"samples": []}
    truth["ak8963"] = {"samples": []}
    truth["bmp280"] = {}
    mpu = Mpu9250(clock, log, truth["mpu9250"]["samples"],
                  address=0x69 if name == "mpu-0x69" else 0x68,
                  who_am_i=0x70 if name == "whoami-0x70" else 0x71,
                  sampling=name != "no-data-ready")
    truth["mpu9250"].update({"address": mpu.address, "who_am_i": mpu.who_am_i,
                             "clock_error": mpu.clock_error, "sampling": mpu.sampling})
    chips = [mpu]
    if name != "no-ak8963":
        ak = Ak8963(clock, log, truth["ak8963"]["samples"], mpu)
        truth["ak8963"].update({"present": True, "asa": list(ASA),
                                "clock_error": ak.clock_error})
        chips.append(ak)
    else:
        ak = None
        truth["ak8963"]["present"] = False
    if name != "no-bmp280":
        bmp = Bmp280(clock, log, truth["bmp280"], address=0x77 if name == "bmp280-0x77" else 0x76,
                     chip_id=0x60 if name == "bme280-id" else 0x58)
        truth["bmp280"]["present"] = True
        chips.append(bmp)
    else:
        truth["bmp280"]["present"] = False
    machine.bus.chips = chips
    if name == "mpu-leaves":
        def leave():
            mpu.leave()
            if ak is not None:
                ak.present = False

        def back():
            mpu.come_back()
            if ak is not None:
                ak.present = True
                ak.power_on()
            if machine.i2c0.mode in ("keep", "busy"):
                machine.bus.hold_sda(HOLD_BITS)

        machine.at(LEAVE_AT_S, leave, "scenario: MPU-9250 leaves the bus")
        machine.at(LEAVE_AT_S + AWAY_S, back, "scenario: MPU-9250 comes back")
        truth["leave_s"] = LEAVE_AT_S
        truth["back_s"] = LEAVE_AT_S + AWAY_S
    return mpu
