/*
 * mjs_nn.h: neural-network layers of the mjswarm on-board policy.
 *
 * float32 only, no allocation: every buffer is passed in by the caller. Weights are laid
 * out as torch stores them: a dense layer's weight is [out][in] row-major
 * (torch.nn.Linear.weight), y = W x + b.
 */
#ifndef MJS_NN_H
#define MJS_NN_H

/* Activations the trainer offers (mjswarm_train.networks.ACTIVATIONS). */
enum {
  MJS_ACT_NONE = 0,
  MJS_ACT_TANH = 1,
  MJS_ACT_RELU = 2,
  MJS_ACT_ELU = 3,   /* alpha = 1 */
  MJS_ACT_GELU = 4,  /* exact (erf) form, torch's default */
  MJS_ACT_SILU = 5
};

/* Most tokens the attention block handles (the policy has 1 or 2). */
#define MJS_MAX_TOKENS 4

typedef struct {
  int in, out;
  const float *weight; /* [out][in] */
  const float *bias;   /* [out] */
} mjs_dense_t;

/* Dense layers with `activation` after every one of them. */
typedef struct {
  int num_layers;
  const mjs_dense_t *layers;
  int activation;
} mjs_mlp_t;

/* torch.nn.MultiheadAttention (batch_first, self-attention, no dropout). */
typedef struct {
  int embed, heads;      /* embed % heads == 0 */
  const float *in_weight; /* [3 * embed][embed]: rows of W_q, then W_k, then W_v */
  const float *in_bias;   /* [3 * embed] */
  mjs_dense_t out;        /* out_proj */
} mjs_attention_t;

/* y[out] = W x[in] + b; x and y must not alias. */
void mjs_dense(const mjs_dense_t *layer, const float *x, float *y);

/* In place over x[n]; returns 0, or -1 for an unknown activation (x untouched). */
int mjs_activate(int activation, float *x, int n);

/* Runs the MLP on x; the last layer writes `out`. out and scratch hold the widest layer
 * output; neither may alias x. With no layers, x is copied (width `in_width`). */
void mjs_mlp(const mjs_mlp_t *mlp, const float *x, int in_width, float *out, float *scratch);

/* In place over x[n]: (x - mean) / sqrt(var + eps) * weight + bias, biased variance. */
void mjs_layer_norm(float *x, int n, const float *weight, const float *bias, float eps);

/* Self-attention over tokens[num_tokens][embed] -> out[num_tokens][embed] (after out_proj).
 * work: 4 * num_tokens * embed floats. num_tokens <= MJS_MAX_TOKENS. */
void mjs_attention(const mjs_attention_t *att, const float *tokens, int num_tokens,
                   float *out, float *work);

#endif /* MJS_NN_H */
