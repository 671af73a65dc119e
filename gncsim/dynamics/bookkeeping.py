"""Columns of the per-flight bookkeeping array ``aux (N, N_AUX)`` that the compiled plant carries between calls."""

from __future__ import annotations

__all__ = ["AUX_NAMES", "N_AUX", "A_T", "A_APOGEE", "A_NEXT_CHUTE", "A_PEND_IDX", "A_PEND_T", "A_AFTER_T", "A_CDA",
           "A_RX", "A_RY", "A_RZ", "A_LAST_LOG", "A_STEPS", "A_VZPREV", "A_DONE", "A_LIFTOFF",
           "A_OPEN_IDX", "A_OPEN_T", "A_FILL_T", "A_CDA0", "A_VOL0",
           "A_ALT_NEXT_T", "A_ALT_LAST_T", "A_ALT_PF", "A_ALT_PREF", "A_ALT_H", "A_ALT_HMAX", "A_ALT_APOGEE"]

#: Time, apogee flag, next parachute to arm, pending opening (index, time), time of an
#: ``after`` trigger, open drag area, rail origin, time of the last log row, steps taken, done flag,
#: lift-off time (NaN until the thrust first exceeds the weight on the rail); the canopy opening
#: (index of the last parachute to open, -1 before; start time and filling time of its opening, s; drag
#: area and added-air volume, m² and m³, of the canopy it replaces); the altimeter (:mod:`.altimeter`: time of its
#: next and last sample, filtered and pad pressure, Pa, its altitude and running maximum, m, apogee-detected flag).
AUX_NAMES = (
    "t", "apogee_reached", "next_chute", "pending_open_index", "pending_open_time",
    "after_trigger_time", "cda", "rail_x0", "rail_y0", "rail_z0", "last_log_t", "steps", "done", "liftoff_t",
    "open_index", "open_start_t", "fill_time", "cda_before", "volume_before",
    "altimeter_next_t", "altimeter_last_t", "altimeter_pressure", "altimeter_pad_pressure", "altimeter_altitude",
    "altimeter_max_altitude", "altimeter_apogee",
)
N_AUX = len(AUX_NAMES)
(A_T, A_APOGEE, A_NEXT_CHUTE, A_PEND_IDX, A_PEND_T, A_AFTER_T, A_CDA, A_RX, A_RY, A_RZ, A_LAST_LOG, A_STEPS,
 A_DONE, A_LIFTOFF, A_OPEN_IDX, A_OPEN_T, A_FILL_T, A_CDA0, A_VOL0, A_ALT_NEXT_T, A_ALT_LAST_T, A_ALT_PF, A_ALT_PREF,
 A_ALT_H, A_ALT_HMAX, A_ALT_APOGEE) = range(N_AUX)
#: The old name of the ``steps`` column.
A_VZPREV = A_STEPS
