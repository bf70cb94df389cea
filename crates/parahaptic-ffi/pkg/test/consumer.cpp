// The C++ twin of consumer.c: the header used from C++ (extern "C", no C-only constructs).
#include <parahaptic.h>

#include <array>
#include <cstdio>
#include <memory>

int main() {
    if (ph_abi_version() != PH_ABI_VERSION) {
        std::fprintf(stderr, "ABI mismatch: library %u, header %u\n", ph_abi_version(),
                     static_cast<unsigned>(PH_ABI_VERSION));
        return 2;
    }
    PhDesign design{};
    PhServo *raw = nullptr;
    if (ph_design_paper(&design) != PH_STATUS_OK ||
        ph_servo_create(&design, nullptr, nullptr, &raw) != PH_STATUS_OK) {
        std::fprintf(stderr, "ph_servo_create failed\n");
        return 3;
    }
    std::unique_ptr<PhServo, PhStatus (*)(PhServo *)> servo(raw, ph_servo_destroy);
    const std::array<double, 6> home{0.0, 0.0, 0.15, 0.0, 0.0, 0.0};
    PhStepInput in{};
    if (ph_ik(servo.get(), home.data(), in.q_a, in.theta5) != PH_STATUS_OK) {
        std::fprintf(stderr, "ph_ik failed\n");
        return 4;
    }
    in.wrench[2] = 1.0;
    PhStepOutput out{};
    const PhStatus st = ph_servo_step(servo.get(), &in, &out);
    if (st != PH_STATUS_OK) {
        std::fprintf(stderr, "step: %s\n", ph_status_string(static_cast<int32_t>(st)));
        return 5;
    }
    std::printf("parahaptic %s abi %u (C++): z %.4f m, torques", ph_version(), ph_abi_version(),
                out.pose[2]);
    for (double t : out.torques) std::printf(" %.6f", t);
    std::printf("\n");
    return 0;
}
