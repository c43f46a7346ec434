/* TEST STUB, not the firmware: the few stabilizer_types.h types the mjswarm app uses, with
 * the firmware's field names (crazyflie-firmware src/modules/interface/stabilizer_types.h),
 * so the app compiles on the host. */
#ifndef STUB_STABILIZER_TYPES_H
#define STUB_STABILIZER_TYPES_H
#include <stdbool.h>
#include <stdint.h>

typedef union { struct { float x, y, z; }; float axis[3]; } Axis3f;
typedef struct { uint32_t timestamp; float x, y, z; } point_t;
typedef point_t velocity_t;
typedef struct { uint32_t timestamp; float roll, pitch, yaw; } attitude_t;
typedef struct {
  uint32_t timestamp;
  union { struct { float q0, q1, q2, q3; }; struct { float x, y, z, w; }; };
} quaternion_t;
typedef struct { Axis3f acc; Axis3f gyro; Axis3f mag; } sensorData_t;
typedef struct {
  attitude_t attitude; quaternion_t attitudeQuaternion; point_t position; velocity_t velocity;
} state_t;
typedef enum { modeDisable = 0, modeAbs, modeVelocity } stab_mode_t;
typedef struct {
  point_t position;
  struct { stab_mode_t x, y, z, roll, pitch, yaw, quat; } mode;
} setpoint_t;
typedef enum { controlModeLegacy = 0, controlModeForceTorque = 1, controlModeForce = 2 } control_mode_t;
typedef struct {
  union {
    struct { int16_t roll, pitch, yaw; float thrust; };
    struct { float thrustSi; float torque[3]; };
    float normalizedForces[4];
  };
  control_mode_t controlMode;
} control_t;

#define RATE_1000_HZ 1000
#define RATE_100_HZ 100
#define RATE_MAIN_LOOP RATE_1000_HZ
#define RATE_DO_EXECUTE(RATE_HZ, TICK) ((TICK % (RATE_MAIN_LOOP / RATE_HZ)) == 0)
#endif
