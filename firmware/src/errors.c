/* errors.c - names of the SINS_E codes. */
#include "sins/sins_types.h"

const char *sins_strerror(int32_t err)
{
    switch (err < 0 ? -err : err) {
    case SINS_OK: return "ok";
    case SINS_EINVAL: return "invalid argument";
    case SINS_EEND: return "end of data";
    case SINS_EIO: return "device or bus error";
    case SINS_EBUSY: return "busy";
    case SINS_ENOENT: return "no such item";
    case SINS_ENOSPC: return "does not fit";
    case SINS_ECAL_NAN: return "calibration holds NaN or infinity";
    case SINS_ECAL_AXIS: return "calibration axis (row of K or Kp) is not a unit vector";
    case SINS_ECAL_SINGULAR: return "calibration matrix K is singular";
    case SINS_ECAL_ILLCOND: return "calibration matrix K is ill-conditioned";
    case SINS_ECAL_SCALE: return "calibration scale is not within [nominal/2.5, 2.5 nominal]";
    case SINS_ECAL_K0: return "calibration K0 differs from Kp K^-1 by more than 1e-9";
    case SINS_ECAL_BIAS: return "calibration bias is at or beyond full scale";
    case SINS_ECAL_POS: return "calibration sensor position is beyond 1 m";
    case SINS_ECAL_NOISE: return "calibration noise is not within (0, full scale)";
    case SINS_ECAL_FIXED: return "calibration does not fit the fixed-point formats";
    case SINS_ECAL_G: return "calibration g_mps2 is out of range";
    case SINS_ECAL_EQ9: return "calibration fails the |a| = g check (eq. 9) in a pose";
    case SINS_ECAL_THERMAL: return "calibration thermal model is out of range (t_ref_c, degree)";
    case SINS_ECAL_GSENS: return "calibration gyro g-sensitivity is beyond 0.01 rad/s per m/s^2";
    case SINS_EFRAME_DLC: return "CAN frame length is not 8";
    case SINS_EFRAME_CRC: return "CAN frame checksum is wrong";
    case SINS_EFRAME_CMD: return "CAN command code is unknown";
    case SINS_EFRAME_COUNTER: return "CAN command counter repeats the last one";
    case SINS_EFRAME_ARG: return "CAN command argument is out of range";
    default: return "unknown error";
    }
}
