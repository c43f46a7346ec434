/*
 * mjs_policy.h: the actor of an mjswarm export (mjswarm_train.networks.Actor), forward
 * pass in float32 with caller-provided memory.
 *
 *   obs [obs_dim] --(optional VecNormalize statistics)--> x
 *   attention kind: own (19) -> MLP -> e_own; neighbours (6K) -> MLP -> token 0;
 *     SDF (9) -> MLP -> token 1 (token 0 absent when K = 0);
 *     t = LayerNorm(t + MultiheadAttention(t, t, t)); features = [e_own, t_0, t_1]
 *   mlp kind: x -> MLP -> features
 *   features -> head MLP -> action layer -> a [4] (Gaussian means, policy space)
 *   a -> normalised motor forces 0.5 * (clip(a, -1, 1) + 1) in [0, 1], order M1..M4
 *
 * The generated mjs_policy_data.h defines one `static const mjs_policy_t`.
 */
#ifndef MJS_POLICY_H
#define MJS_POLICY_H

#include "mjs_nn.h"

enum { MJS_KIND_ATTENTION = 0, MJS_KIND_MLP = 1 };

typedef struct {
  int kind;
  int obs_dim, action_dim, hidden, num_tokens;
  int max_width;              /* widest layer output (for the scratch buffers) */
  /* input normalisation: x = clip((obs - mean_hi - mean_lo) * inv_std, -clip, clip) */
  int normalize;
  const float *obs_mean_hi;   /* float(mean) */
  const float *obs_mean_lo;   /* float(mean - float(mean)): keeps the float64 mean */
  const float *obs_inv_std;   /* float(1 / sqrt(var + epsilon)) */
  float obs_clip;
  /* attention kind: slices of the normalised observation */
  int own_start, own_size, neighbor_start, neighbor_size, obstacle_start, obstacle_size;
  mjs_mlp_t own_encoder, neighbor_encoder, obstacle_encoder;
  mjs_attention_t attention;
  const float *norm_weight, *norm_bias;
  float norm_eps;
  /* mlp kind */
  mjs_mlp_t flat_encoder;
  /* both */
  mjs_mlp_t head;
  mjs_dense_t action;
} mjs_policy_t;

/* Floats of work memory mjs_policy_forward needs for these dimensions. */
#define MJS_POLICY_WORK_FLOATS(obs_dim, tokens, hidden, max_width) \
  ((obs_dim) + 6 * (tokens) * (hidden) + (1 + (tokens)) * (hidden) + 2 * (max_width))

/* action[action_dim] = actor(obs); returns 0, or -1 on a malformed policy. */
int mjs_policy_forward(const mjs_policy_t *policy, const float *obs, float *work,
                       float *action);

/* forces[n] = clip(0.5 * (clip(a, -1, 1) + 1), 0, 1): the trainer's action mapping. */
void mjs_action_to_forces(const float *action, int n, float *forces);

#endif /* MJS_POLICY_H */
