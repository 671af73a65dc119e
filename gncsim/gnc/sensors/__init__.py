"""Sensor blocks: IMU (eqs. (22)–(24)), barometer, GPS and magnetometer (eqs. (25)–(26)).

Each reads :class:`~gncsim.flight.truth.PlantTruth` and writes its typed message
(:mod:`gncsim.gnc.messages`); each exposes its measurement covariance R and
observation matrix H for the navigation filter (layout: :data:`.base.ERROR_STATE`).
They register in :data:`gncsim.gnc.registry.SENSORS` as ``imu``, ``barometer``,
``gps`` and ``magnetometer``.
"""

from .barometer import Barometer, pressure_altitude
from .base import ERROR_STATE, N_ERROR_STATE, FlightNoise, SensorBlock
from .gps import Gps
from .imu import Imu, InertialErrors, imu_specific_force, lever_arm
from .magnetometer import Magnetometer, WorldMagneticField, compensate

__all__ = ["Barometer", "Gps", "Imu", "Magnetometer", "InertialErrors", "WorldMagneticField", "SensorBlock",
           "FlightNoise", "ERROR_STATE", "N_ERROR_STATE", "compensate", "imu_specific_force", "lever_arm",
           "pressure_altitude"]
