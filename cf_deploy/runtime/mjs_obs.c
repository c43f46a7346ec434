/* mjs_obs.c: see mjs_obs.h. */
#include "mjs_obs.h"

#include <math.h>

#define MJS_DEG_TO_RAD 0.0174532925f

static float clampf(float x, float lo, float hi)
{
  return x < lo ? lo : (x > hi ? hi : x);
}

void mjs_quat_to_rotmat(const float q[4], float r[9])
{
  const float x = q[0], y = q[1], z = q[2], w = q[3];
  r[0] = 1.0f - 2.0f * (y * y + z * z);
  r[1] = 2.0f * (x * y - w * z);
  r[2] = 2.0f * (x * z + w * y);
  r[3] = 2.0f * (x * y + w * z);
  r[4] = 1.0f - 2.0f * (x * x + z * z);
  r[5] = 2.0f * (y * z - w * x);
  r[6] = 2.0f * (x * z - w * y);
  r[7] = 2.0f * (y * z + w * x);
  r[8] = 1.0f - 2.0f * (x * x + y * y);
}

void mjs_own_state(const mjs_own_input_t *own, float out[MJS_OWN_SIZE])
{
  for (int i = 0; i < 3; ++i) {
    out[i] = own->position[i] - own->goal[i];
    out[3 + i] = own->velocity[i];
    out[15 + i] = own->gyro_dps[i] * MJS_DEG_TO_RAD;
  }
  mjs_quat_to_rotmat(own->quat_xyzw, out + 6);
  out[18] = own->position[2];
}

void mjs_neighbor_block(const mjs_obs_layout_t *layout, const float self_position[3],
                        const float self_velocity[3], const mjs_neighbor_t *neighbors,
                        int count, float *out)
{
  enum { MAX_K = 32 };
  const int k = layout->num_neighbors < MAX_K ? layout->num_neighbors : MAX_K;
  int chosen[MAX_K];
  float best[MAX_K];
  int have = 0;
  /* insertion into a sorted list of the k nearest; strict < keeps the lower index first
   * among equal distances, like the env's stable argsort */
  for (int j = 0; j < count; ++j) {
    float d2 = 0.0f;
    for (int c = 0; c < 3; ++c) {
      const float d = neighbors[j].position[c] - self_position[c];
      d2 += d * d;
    }
    int p = have < k ? have : k;
    if (p == k && (k == 0 || !(d2 < best[k - 1]))) continue;
    while (p > 0 && d2 < best[p - 1]) {
      if (p < k) {
        best[p] = best[p - 1];
        chosen[p] = chosen[p - 1];
      }
      --p;
    }
    best[p] = d2;
    chosen[p] = j;
    if (have < k) ++have;
  }
  for (int s = 0; s < layout->num_neighbors; ++s) {
    float *slot = out + MJS_NEIGHBOR_SIZE * s;
    if (s < have) {
      const mjs_neighbor_t *n = &neighbors[chosen[s]];
      for (int c = 0; c < 3; ++c) {
        slot[c] = clampf(n->position[c] - self_position[c], -layout->rel_pos_clip,
                         layout->rel_pos_clip);
        slot[3 + c] = clampf(n->velocity[c] - self_velocity[c], -layout->rel_vel_clip,
                             layout->rel_vel_clip);
      }
    } else {
      for (int c = 0; c < MJS_NEIGHBOR_SIZE; ++c) slot[c] = 0.0f;
    }
  }
}

void mjs_sdf_block(const mjs_obs_layout_t *layout, const float self_position[3],
                   const mjs_cylinder_t *cylinders, int count, float out[MJS_SDF_SIZE])
{
  const float h = layout->sdf_spacing;
  const float grid[3] = {-h, 0.0f, h};
  for (int ix = 0; ix < 3; ++ix) {
    const float px = self_position[0] + grid[ix];
    for (int iy = 0; iy < 3; ++iy) {
      const float py = self_position[1] + grid[iy];
      float m = layout->sdf_clip;
      for (int j = 0; j < count; ++j) {
        const float dx = px - cylinders[j].x, dy = py - cylinders[j].y;
        const float d2 = dx * dx + dy * dy, reach = m + cylinders[j].radius;
        /* sqrt(d2) - r < m needs d2 < (m + r)^2 with m + r > 0: skip the square root of
         * every cylinder that cannot lower the minimum (most of them) */
        if (reach <= 0.0f || d2 >= reach * reach) continue;
        const float d = sqrtf(d2) - cylinders[j].radius;
        m = d < m ? d : m;
      }
      out[3 * ix + iy] = m;
    }
  }
}

void mjs_build_observation(const mjs_obs_layout_t *layout, const mjs_own_input_t *own,
                           const mjs_neighbor_t *neighbors, int num_neighbors,
                           const mjs_cylinder_t *cylinders, int num_cylinders, float *obs)
{
  mjs_own_state(own, obs + layout->own_offset);
  mjs_neighbor_block(layout, own->position, own->velocity, neighbors, num_neighbors,
                     obs + layout->neighbor_offset);
  mjs_sdf_block(layout, own->position, cylinders, num_cylinders,
                obs + layout->obstacle_offset);
}
