// sins-calib --method thermal (thermal.cpp, docs/calibration.md).
#ifndef SINS_CALIB_THERMAL_HPP
#define SINS_CALIB_THERMAL_HPP

struct thermal_opts {
    const char *in = nullptr;       // the sweep, recording v1 with temp_* columns
    const char *base = nullptr;     // --base CAL.json: the calibration at t_ref
    const char *out = nullptr;      // -o OUT.json: the base plus the thermal model
    const char *plot_dir = nullptr; // --plot DIR
    int degree = 3;                 // --degree N (1..3)
    bool has_t_ref = false;         // --t-ref C (default: the base's model's, else 25)
    double t_ref_c = 25.0;
};

// Exit status: 0, or 2 with "FILE:LINE: reason" / "FILE: reason" on stderr.
int calib_thermal(const thermal_opts &o);

#endif
