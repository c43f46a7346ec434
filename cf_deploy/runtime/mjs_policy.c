/* mjs_policy.c: see mjs_policy.h. */
#include "mjs_policy.h"

static void encode_tokens(const mjs_policy_t *p, const float *x, float *features,
                          float *tokens, float *attended, float *att_work,
                          float *scratch)
{
  const int h = p->hidden;
  int t = 0;
  mjs_mlp(&p->own_encoder, x + p->own_start, p->own_size, features, scratch);
  if (p->num_tokens == 2) {
    mjs_mlp(&p->neighbor_encoder, x + p->neighbor_start, p->neighbor_size, tokens, scratch);
    t = 1;
  }
  mjs_mlp(&p->obstacle_encoder, x + p->obstacle_start, p->obstacle_size, tokens + t * h,
          scratch);
  mjs_attention(&p->attention, tokens, p->num_tokens, attended, att_work);
  for (int i = 0; i < p->num_tokens; ++i) {
    float *dst = features + h * (1 + i);
    for (int j = 0; j < h; ++j) dst[j] = tokens[i * h + j] + attended[i * h + j];
    mjs_layer_norm(dst, h, p->norm_weight, p->norm_bias, p->norm_eps);
  }
}

int mjs_policy_forward(const mjs_policy_t *p, const float *obs, float *work, float *action)
{
  const int h = p->hidden, t = p->num_tokens;
  if (p->num_tokens < 1 || p->num_tokens > 2 || p->max_width < 1) return -1;
  float *x = work;
  float *tokens = x + p->obs_dim;
  float *attended = tokens + t * h;
  float *att_work = attended + t * h;        /* 4 t h */
  float *features = att_work + 4 * t * h;    /* (1 + t) h */
  float *buf_a = features + (1 + t) * h;
  float *buf_b = buf_a + p->max_width;
  const float *in = obs;
  if (p->normalize) {
    for (int i = 0; i < p->obs_dim; ++i) {
      const float z = ((obs[i] - p->obs_mean_hi[i]) - p->obs_mean_lo[i]) * p->obs_inv_std[i];
      x[i] = z < -p->obs_clip ? -p->obs_clip : (z > p->obs_clip ? p->obs_clip : z);
    }
    in = x;
  }
  int feature_width;
  if (p->kind == MJS_KIND_ATTENTION) {
    encode_tokens(p, in, features, tokens, attended, att_work, buf_a);
    feature_width = (1 + t) * h;
  } else if (p->kind == MJS_KIND_MLP) {
    mjs_mlp(&p->flat_encoder, in, p->obs_dim, features, buf_a);
    feature_width = h;
  } else {
    return -1;
  }
  mjs_mlp(&p->head, features, feature_width, buf_b, buf_a);
  mjs_dense(&p->action, buf_b, action);
  return 0;
}

void mjs_action_to_forces(const float *action, int n, float *forces)
{
  for (int i = 0; i < n; ++i) {
    float a = action[i];
    a = a < -1.0f ? -1.0f : (a > 1.0f ? 1.0f : a);
    float f = 0.5f * (a + 1.0f);
    forces[i] = f < 0.0f ? 0.0f : (f > 1.0f ? 1.0f : f);
  }
}
