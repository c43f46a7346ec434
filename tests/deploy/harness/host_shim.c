/* Test harness: the runtime behind a flat ctypes interface. */
#include <stddef.h>
#include "mjs_policy_data.h"

_Static_assert(sizeof(mjs_own_input_t) == 16 * sizeof(float), "flat own input");
_Static_assert(sizeof(mjs_neighbor_t) == 6 * sizeof(float), "flat neighbour");
_Static_assert(sizeof(mjs_cylinder_t) == 3 * sizeof(float), "flat cylinder");

int shim_obs_dim(void) { return MJS_OBS_DIM; }

/* obs [n][D] -> actions [n][4], forces [n][4] */
int shim_forward(const float *obs, int n, float *actions, float *forces)
{
  static float work[MJS_POLICY_WORK];
  for (int i = 0; i < n; ++i) {
    if (mjs_policy_forward(&mjs_policy, obs + (size_t)i * MJS_OBS_DIM, work,
                           actions + 4 * i) != 0) return -1;
    mjs_action_to_forces(actions + 4 * i, 4, forces + 4 * i);
  }
  return 0;
}

/* The builder with an explicit layout (any K); own: 16 floats (mjs_own_input_t). */
void shim_build(int k, float pos_clip, float vel_clip, float spacing, float sdf_clip,
                const float *own, const float *neighbors, int n_nb, const float *cyl,
                int n_cyl, float *obs)
{
  const mjs_obs_layout_t lay = {k, 0, MJS_OWN_SIZE, MJS_OWN_SIZE + MJS_NEIGHBOR_SIZE * k,
                                pos_clip, vel_clip, spacing, sdf_clip};
  mjs_build_observation(&lay, (const mjs_own_input_t *)own, (const mjs_neighbor_t *)neighbors,
                        n_nb, (const mjs_cylinder_t *)cyl, n_cyl, obs);
}

/* The generated layout constants: k, offsets, clips. */
void shim_layout(int *ints, float *floats)
{
  ints[0] = mjs_obs_layout.num_neighbors; ints[1] = mjs_obs_layout.own_offset;
  ints[2] = mjs_obs_layout.neighbor_offset; ints[3] = mjs_obs_layout.obstacle_offset;
  floats[0] = mjs_obs_layout.rel_pos_clip; floats[1] = mjs_obs_layout.rel_vel_clip;
  floats[2] = mjs_obs_layout.sdf_spacing; floats[3] = mjs_obs_layout.sdf_clip;
}

/* Touch the golden arrays so -Wunused-const-variable stays quiet. */
int shim_golden_sizes(void)
{
  return (int)(sizeof(mjs_golden_obs) + sizeof(mjs_golden_action) + sizeof(mjs_golden_forces)
               + sizeof(mjs_golden_own) + sizeof(mjs_golden_neighbors)
               + sizeof(mjs_golden_cylinders));
}
