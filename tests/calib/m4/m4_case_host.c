/* m4_case_host: the m4_case.h case on the host; prints rc and the hash. */
#include <stdio.h>

#include "m4_case.h"

int main(void)
{
    cal_pose_t poses[6];
    sins_cal_t out;
    cal_six_report_t rep;
    m4_case_poses(poses);
    const cal_nominal_t na = {M4_CASE_SA, 32767, 0xF};
    const cal_nominal_t ng = {16.4 * 57.29577951308232, 32767, 0xF};
    const int32_t rc = cal_six_compute(poses, 9.80665, 0.05, &na, &ng, NULL, &out, &rep);
    printf("rc=%d\nhash=%u\n", (int)rc, rc == 0 ? (unsigned)m4_case_hash(&out, &rep) : 0u);
    return 0;
}
