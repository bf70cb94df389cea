/* A program linked against the installed libparahaptic (the install test builds it with
 * pkg-config and with CMake, as C and as C++): checks the library's ABI version against the
 * header's, runs one servo step at the homing pose and prints the torques. Exit 0 on success. */
#include <parahaptic.h>
#include <stdio.h>
#include <string.h>

int main(void) {
    if (ph_abi_version() != PH_ABI_VERSION) {
        fprintf(stderr, "ABI mismatch: library %u, header %u\n", ph_abi_version(), PH_ABI_VERSION);
        return 2;
    }
    PhDesign design;
    PhServo *servo = NULL;
    if (ph_design_paper(&design) != PH_STATUS_OK ||
        ph_servo_create(&design, NULL, NULL, &servo) != PH_STATUS_OK) {
        fprintf(stderr, "ph_servo_create failed\n");
        return 3;
    }
    /* The motor angles and θ5 readings at home (0, 0, 150 mm, 0, 0, 0) from the IK. */
    const double home[6] = {0.0, 0.0, 0.15, 0.0, 0.0, 0.0};
    PhStepInput in;
    memset(&in, 0, sizeof in);
    if (ph_ik(servo, home, in.q_a, in.theta5) != PH_STATUS_OK) {
        fprintf(stderr, "ph_ik failed\n");
        ph_servo_destroy(servo);
        return 4;
    }
    in.wrench[2] = 1.0; /* 1 N up */
    PhStepOutput out;
    PhStatus st = ph_servo_step(servo, &in, &out);
    ph_servo_destroy(servo);
    if (st != PH_STATUS_OK) {
        fprintf(stderr, "step: %s\n", ph_status_string((int32_t)st));
        return 5;
    }
    printf("parahaptic %s abi %u: z %.4f m, torques", ph_version(), ph_abi_version(), out.pose[2]);
    for (int k = 0; k < 6; k++) printf(" %.6f", out.torques[k]);
    printf("\n");
    return 0;
}
