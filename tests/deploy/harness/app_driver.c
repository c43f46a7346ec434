/* Test harness: drives the generated app's firmware entry points from flat arrays. */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include "stabilizer_types.h"
#include "controller.h"
#include "app_channel.h"
#include "mjs_app.h"

static char g_log[512];

void stub_debug_print(const char *fmt, ...)
{
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(g_log, sizeof(g_log), fmt, ap);
  va_end(ap);
}

size_t appchannelReceiveDataPacket(void *buffer, size_t length, int timeout_ms)
{
  (void)buffer; (void)length; (void)timeout_ms;
  return 0;
}

const char *driver_log(void) { return g_log; }

/* own: pos 3, vel 3, quat xyzw 4, gyro deg/s 3; goal used when goal_mode == 1 (setpoint).
 * Returns the control mode; forces[4] out. */
int driver_step(const float *own, const float *goal, int goal_mode, unsigned tick,
                float *forces)
{
  static control_t control;
  setpoint_t sp;
  sensorData_t sensors;
  state_t state;
  memset(&sp, 0, sizeof(sp));
  memset(&sensors, 0, sizeof(sensors));
  memset(&state, 0, sizeof(state));
  state.position.x = own[0]; state.position.y = own[1]; state.position.z = own[2];
  state.velocity.x = own[3]; state.velocity.y = own[4]; state.velocity.z = own[5];
  state.attitudeQuaternion.x = own[6]; state.attitudeQuaternion.y = own[7];
  state.attitudeQuaternion.z = own[8]; state.attitudeQuaternion.w = own[9];
  sensors.gyro.x = own[10]; sensors.gyro.y = own[11]; sensors.gyro.z = own[12];
  if (goal_mode == 1) {
    sp.mode.x = sp.mode.y = sp.mode.z = modeAbs;
    sp.position.x = goal[0]; sp.position.y = goal[1]; sp.position.z = goal[2];
  }
  controllerOutOfTree(&control, &sp, &sensors, &state, tick);
  memcpy(forces, control.normalizedForces, 4 * sizeof(float));
  return (int)control.controlMode;
}
