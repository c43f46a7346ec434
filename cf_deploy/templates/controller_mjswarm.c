/*
 * controller_mjswarm.c: the mjswarm policy as the Crazyflie's out-of-tree controller.
 *
 * Shaped like the firmware's controller_lee.c: a self struct, a pure step function
 * (state estimate + world inputs -> four normalised motor forces, no firmware calls), and
 * thin firmware wrappers. Runs at 100 Hz (RATE_DO_EXECUTE), the policy's control rate;
 * between runs the stabilizer keeps the last output. Output: controlModeForce,
 * normalizedForces[0..3] = motors M1..M4 (front-right, back-right, back-left, front-left).
 */
#include <stdbool.h>
#include <stdint.h>

#include "stabilizer_types.h"
#include "controller.h"
#include "debug.h"

#include "mjs_app.h"
#include "mjs_policy_data.h"

typedef struct {
  mjs_world_t world;               /* last consistent inputs (mjs_app.h) */
  float obs[MJS_OBS_DIM];
  float action[MJS_ACTION_DIM];    /* policy space, unclipped */
  float forces[MJS_ACTION_DIM];    /* normalised, [0, 1] */
  float work[MJS_POLICY_WORK];
  uint32_t steps;
  bool golden_ok;
} mjsController_t;

static mjsController_t g_self;

void mjsControllerInit(mjsController_t *self)
{
  *self = (mjsController_t){0};
}

/* The pure step: own estimate + world -> self->forces (and obs, action). */
void mjsControllerStep(mjsController_t *self, const mjs_own_input_t *own,
                       const mjs_world_t *world)
{
  mjs_build_observation(&mjs_obs_layout, own, world->neighbors, world->num_neighbors,
                        world->cylinders, world->num_cylinders, self->obs);
  if (mjs_policy_forward(&mjs_policy, self->obs, self->work, self->action) != 0) {
    for (int i = 0; i < MJS_ACTION_DIM; ++i) self->forces[i] = 0.0f;
    return;
  }
  mjs_action_to_forces(self->action, MJS_ACTION_DIM, self->forces);
  self->steps++;
}

static float max_abs_diff(const float *a, const float *b, int n)
{
  float m = 0.0f;
  for (int i = 0; i < n; ++i) {
    const float d = a[i] > b[i] ? a[i] - b[i] : b[i] - a[i];
    m = d > m ? d : m;
  }
  return m;
}

/* Rebuilds the golden observation from the golden inputs and runs the network; true when
 * observation, action and forces match the generator's (torch) values. */
bool mjsControllerTest(mjsController_t *self)
{
  static mjs_world_t world;
  world.has_goal = 1;
  world.num_neighbors = MJS_GOLDEN_NUM_NEIGHBORS;
  for (int i = 0; i < MJS_GOLDEN_NUM_NEIGHBORS; ++i) world.neighbors[i] = mjs_golden_neighbors[i];
  world.num_cylinders = MJS_GOLDEN_NUM_CYLINDERS;
  for (int i = 0; i < MJS_GOLDEN_NUM_CYLINDERS; ++i) world.cylinders[i] = mjs_golden_cylinders[i];
  mjsControllerStep(self, &mjs_golden_own, &world);
  const float e_obs = max_abs_diff(self->obs, mjs_golden_obs, MJS_OBS_DIM);
  const float e_act = max_abs_diff(self->action, mjs_golden_action, MJS_ACTION_DIM);
  const float e_frc = max_abs_diff(self->forces, mjs_golden_forces, MJS_ACTION_DIM);
  self->golden_ok = e_obs <= MJS_GOLDEN_TOLERANCE && e_act <= MJS_GOLDEN_TOLERANCE
                    && e_frc <= MJS_GOLDEN_TOLERANCE;
  DEBUG_PRINT("mjswarm %s: golden obs err %d, action err %d (1e-6 units) %s\n",
              MJS_CHECKPOINT_NAME, (int)(e_obs * 1e6f), (int)(e_act * 1e6f),
              self->golden_ok ? "PASS" : "FAIL");
  self->steps = 0;
  return self->golden_ok;
}

/* ------------------------------------------------------------ firmware wrappers */

void controllerOutOfTreeInit(void)
{
  mjsControllerInit(&g_self);
}

bool controllerOutOfTreeTest(void)
{
  return mjsControllerTest(&g_self);
}

void controllerOutOfTree(control_t *control, const setpoint_t *setpoint,
                         const sensorData_t *sensors, const state_t *state,
                         const uint32_t tick)
{
  mjsAppTick(tick);
  if (!RATE_DO_EXECUTE(RATE_100_HZ, tick)) {
    return;
  }
  (void)mjsAppSnapshot(&g_self.world, tick);
  const bool from_setpoint = setpoint->mode.x == modeAbs && setpoint->mode.y == modeAbs
                             && setpoint->mode.z == modeAbs;
  control->controlMode = controlModeForce;
  if (!from_setpoint && !g_self.world.has_goal) {
    for (int i = 0; i < MJS_ACTION_DIM; ++i) control->normalizedForces[i] = 0.0f;
    return;
  }
  const mjs_own_input_t own = {
    {state->position.x, state->position.y, state->position.z},
    {state->velocity.x, state->velocity.y, state->velocity.z},
    {state->attitudeQuaternion.x, state->attitudeQuaternion.y, state->attitudeQuaternion.z,
     state->attitudeQuaternion.w},
    {sensors->gyro.x, sensors->gyro.y, sensors->gyro.z},
    {from_setpoint ? setpoint->position.x : g_self.world.goal[0],
     from_setpoint ? setpoint->position.y : g_self.world.goal[1],
     from_setpoint ? setpoint->position.z : g_self.world.goal[2]},
  };
  mjsControllerStep(&g_self, &own, &g_self.world);
  for (int i = 0; i < MJS_ACTION_DIM; ++i) control->normalizedForces[i] = g_self.forces[i];
}

#ifdef CONFIG_APP_ENABLE
#include "app.h"
#include "app_channel.h"

/* The app task: feeds the interface of mjs_app.h from the app channel (cflib:
 * cf.appchannel.send_packet). */
void appMain(void)
{
  uint8_t packet[APPCHANNEL_MTU];
  while (1) {
    const size_t n = appchannelReceiveDataPacket(packet, sizeof(packet),
                                                 APPCHANNEL_WAIT_FOREVER);
    if (n > 0) (void)mjsAppHandlePacket(packet, n);
  }
}
#endif
