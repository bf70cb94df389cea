/*
 * Virtual wall on the parahaptic servo runtime.
 *
 * A scripted hand holds the handle and presses the plate down through a horizontal wall at
 * z = wall_z (with some sideways and tilting motion), at a fixed servo rate. Every step:
 *   1. the device's encoders are simulated from the scripted pose (ph_ik),
 *   2. ph_servo_sense turns them into the pose (motor-only FK, checked by the θ5 sensors),
 *   3. the wall's wrench is computed from that pose: F_z = k·(wall_z - z) - b·ż while penetrating
 *      (never pulling), with ż a backward difference of the sensed pose,
 *   4. ph_servo_actuate turns it into the six motor torques (eq 34, limits, singularity scaling).
 * The loop runs as fast as it can on a simulated clock (or, with --realtime, sleeps to the rate)
 * and measures each step's compute time (steps 2-4) with clock_gettime(CLOCK_MONOTONIC).
 *
 * Energy: the work the rendered force does on the hand, E = Σ F_k · (p_{k+1} - p_k) (zero-order
 * hold). A passive wall returns no more than it absorbed: E_end <= 0 once the hand has left.
 *
 * Usage: wall [--rate HZ] [--stiffness N/m] [--damping Ns/m] [--duration s] [--depth m]
 *             [--log-every N] [--realtime]
 * Output: "log ..." lines (time, pose z, rendered F_z, torques), then "energy ..." and
 * "timing ..." summary lines, key=value separated by spaces.
 */
#define _POSIX_C_SOURCE 199309L
#include "parahaptic.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now_ns(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The scripted hand: two presses per `period` seconds from z0 down by `depth`, plus sway. */
static void hand_pose(double t, double depth, double period, double pose[6]) {
    const double pi = 3.14159265358979323846;
    double press = 0.5 * (1.0 - cos(2.0 * pi * t / period));
    pose[0] = 0.010 * sin(2.0 * pi * 0.5 * t);
    pose[1] = 0.005 * sin(2.0 * pi * 0.3 * t + 0.4);
    pose[2] = 0.160 - depth * press;
    pose[3] = 0.05 * sin(2.0 * pi * 0.4 * t);
    pose[4] = -0.03 * sin(2.0 * pi * 0.25 * t);
    pose[5] = 0.08 * sin(2.0 * pi * 0.2 * t);
}

int main(int argc, char **argv) {
    double rate = 1000.0, k = 2000.0, b = 5.0, duration = 2.0, depth = 0.015;
    double wall_z = 0.155;
    long log_every = 0;
    int realtime = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = (i + 1 < argc) ? argv[i + 1] : NULL;
        if (!strcmp(a, "--realtime")) { realtime = 1; continue; }
        if (!v) { fprintf(stderr, "missing value for %s\n", a); return 2; }
        if (!strcmp(a, "--rate")) rate = atof(v);
        else if (!strcmp(a, "--stiffness")) k = atof(v);
        else if (!strcmp(a, "--damping")) b = atof(v);
        else if (!strcmp(a, "--duration")) duration = atof(v);
        else if (!strcmp(a, "--depth")) depth = atof(v);
        else if (!strcmp(a, "--log-every")) log_every = atol(v);
        else { fprintf(stderr, "unknown option %s\n", a); return 2; }
        i++;
    }
    if (!(rate > 0.0 && duration > 0.0 && k >= 0.0 && b >= 0.0)) {
        fprintf(stderr, "invalid parameters\n");
        return 2;
    }
    const double dt = 1.0 / rate;
    const long steps = (long)(duration * rate + 0.5);
    if (log_every <= 0) log_every = (long)(rate / 100.0) > 0 ? (long)(rate / 100.0) : 1;

    if (ph_abi_version() != PH_ABI_VERSION) {
        fprintf(stderr, "libparahaptic ABI %u, header %u: rebuild against the same version\n",
                ph_abi_version(), (unsigned)PH_ABI_VERSION);
        return 1;
    }
    PhDesign design;
    PhServoSettings settings;
    PhServo *servo = NULL;
    if (ph_design_paper(&design) || ph_servo_settings_default(&settings)) return 1;
    PhMassModel mass = {0.20, 0.05, 0.08, 0.06, 0.03, 0.04};
    PhStatus st = ph_servo_create(&design, &mass, &settings, &servo);
    if (st != PH_STATUS_OK) {
        fprintf(stderr, "ph_servo_create: %s\n", ph_status_string(st));
        return 1;
    }
    double *times = malloc(sizeof(double) * (size_t)steps);
    if (!times) return 1;

    printf("# parahaptic %s virtual wall: rate=%g Hz k=%g N/m b=%g N s/m wall_z=%g m\n",
           ph_version(), rate, k, b, wall_z);
    printf("# log t_s z_m fz_N tau1 tau2 tau3 tau4 tau5 tau6 (N m)\n");

    double energy = 0.0, energy_max = 0.0, stored_max = 0.0, fz_max = 0.0;
    double prev_z = NAN;
    long faults = 0, limited = 0;
    double t_next = now_ns();
    for (long i = 0; i < steps; i++) {
        double t = (double)i * dt;
        double pose[6], next[6], q_a[6], theta5[3];
        hand_pose(t, depth, duration / 2.0, pose);
        hand_pose(t + dt, depth, duration / 2.0, next);
        if (ph_ik(servo, pose, q_a, theta5) != PH_STATUS_OK) {
            fprintf(stderr, "scripted pose unreachable at t=%g\n", t);
            return 1;
        }

        double t0 = now_ns();
        PhStepOutput out;
        ph_servo_sense(servo, q_a, theta5, &out);
        double wrench[6] = {0, 0, 0, 0, 0, 0};
        if (out.status == PH_STATUS_OK) {
            double z = out.pose[2];
            double vz = isnan(prev_z) ? 0.0 : (z - prev_z) / dt;
            prev_z = z;
            double pen = wall_z - z;
            if (pen > 0.0) {
                double fz = k * pen - b * vz;
                wrench[2] = fz > 0.0 ? fz : 0.0; /* a wall pushes, never pulls */
            }
        }
        ph_servo_actuate(servo, wrench, &out);
        double t1 = now_ns();
        times[i] = (t1 - t0) * 1e-3; /* µs */

        if (out.status != PH_STATUS_OK) faults++;
        if (out.flags & (PH_FLAG_TORQUE_LIMITED | PH_FLAG_WRENCH_LIMITED)) limited++;
        /* Work of the rendered force on the hand over this sample (zero-order hold). */
        double dw = 0.0;
        for (int j = 0; j < 3; j++) dw += out.wrench[j] * (next[j] - pose[j]);
        energy += dw;
        if (energy > energy_max) energy_max = energy;
        double pen_next = wall_z - next[2];
        double stored = pen_next > 0.0 ? 0.5 * k * pen_next * pen_next : 0.0;
        if (stored > stored_max) stored_max = stored;
        if (out.wrench[2] > fz_max) fz_max = out.wrench[2];

        if (i % log_every == 0) {
            printf("log %.6f %.6f %.4f %.5f %.5f %.5f %.5f %.5f %.5f\n", t, out.pose[2],
                   out.wrench[2], out.torques[0], out.torques[1], out.torques[2], out.torques[3],
                   out.torques[4], out.torques[5]);
        }
        if (realtime) {
            t_next += dt * 1e9;
            double wait = t_next - now_ns();
            if (wait > 0) {
                struct timespec ts = {(time_t)(wait / 1e9), (long)fmod(wait, 1e9)};
                nanosleep(&ts, NULL);
            }
        }
    }
    qsort(times, (size_t)steps, sizeof(double), cmp_double);
    double p50 = times[steps / 2];
    double p99 = times[(long)(0.99 * (double)(steps - 1))];
    double max = times[steps - 1];
    printf("energy rate=%g delivered_J=%.9e max_delivered_J=%.9e max_stored_J=%.9e fz_max_N=%.4f "
           "faults=%ld limited=%ld steps=%ld\n",
           rate, energy, energy_max, stored_max, fz_max, faults, limited, steps);
    printf("timing rate=%g p50_us=%.3f p99_us=%.3f max_us=%.3f\n", rate, p50, p99, max);
    free(times);
    ph_servo_destroy(servo);
    return faults == 0 ? 0 : 3;
}
