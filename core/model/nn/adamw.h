#pragma once

#include <torch/torch.h>

namespace ls::nn {

// torch::optim::AdamW with each parameter's update fused into one pass over its memory (the
// stock step makes about nine passes and allocates two temporaries per tensor, a sizeable part
// of a VQ-VAE training step). The same update rule, options, state and serialisation as AdamW,
// so checkpoints stay interchangeable; equal to AdamW up to float rounding. Groups with amsgrad,
// and parameters that are not dense contiguous float32, take the stock step.
class FusedAdamW : public torch::optim::AdamW {
public:
    using torch::optim::AdamW::AdamW;
    torch::Tensor step(LossClosure closure = nullptr) override;
};

// Drops the gradients of every parameter the optimiser holds (instead of zeroing them), so the
// next backward pass writes them afresh rather than adding to zeros: the same values, one pass
// over memory less.
void clearGradients(torch::optim::Optimizer& optimizer);

}  // namespace ls::nn
