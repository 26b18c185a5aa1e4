#include "core/model/nn/adamw.h"

#include <cmath>

namespace ls::nn {

namespace {

bool fusable(const torch::Tensor& p) {
    const torch::Tensor& g = p.grad();
    return p.scalar_type() == torch::kFloat32 && p.is_contiguous() && !g.is_sparse() &&
           g.scalar_type() == torch::kFloat32 && g.is_contiguous() && g.sizes() == p.sizes();
}

}  // namespace

torch::Tensor FusedAdamW::step(LossClosure closure) {
    for (auto& group : param_groups_) {
        if (static_cast<torch::optim::AdamWOptions&>(group.options()).amsgrad())
            return torch::optim::AdamW::step(std::move(closure));
        for (auto& p : group.params())
            if (p.grad().defined() && !fusable(p))
                return torch::optim::AdamW::step(std::move(closure));
    }
    torch::NoGradGuard noGrad;
    torch::Tensor loss;
    if (closure) {
        torch::AutoGradMode enable(true);
        loss = closure();
    }
    for (auto& group : param_groups_) {
        const auto& o = static_cast<const torch::optim::AdamWOptions&>(group.options());
        const double beta1 = std::get<0>(o.betas()), beta2 = std::get<1>(o.betas());
        for (auto& p : group.params()) {
            if (!p.grad().defined())
                continue;
            const std::string key = c10::guts::to_string(p.unsafeGetTensorImpl());
            if (state_.find(key) == state_.end()) {
                auto fresh = std::make_unique<torch::optim::AdamWParamState>();
                fresh->step(0);
                fresh->exp_avg(torch::zeros_like(p, torch::MemoryFormat::Preserve));
                fresh->exp_avg_sq(torch::zeros_like(p, torch::MemoryFormat::Preserve));
                state_[key] = std::move(fresh);
            }
            auto& s = static_cast<torch::optim::AdamWParamState&>(*state_[key]);
            if (!s.exp_avg().is_contiguous())  // e.g. restored from an archive
                s.exp_avg(s.exp_avg().contiguous());
            if (!s.exp_avg_sq().is_contiguous())
                s.exp_avg_sq(s.exp_avg_sq().contiguous());
            s.step(s.step() + 1);
            const double correction1 = 1 - std::pow(beta1, double(s.step()));
            const double correction2 = 1 - std::pow(beta2, double(s.step()));
            // AdamW: p *= 1 - lr * wd; m = b1 m + (1 - b1) g; v = b2 v + (1 - b2) g^2;
            // p -= lr / c1 * m / (sqrt(v) / sqrt(c2) + eps).
            const float decay = float(1 - o.lr() * o.weight_decay());
            const bool decays = o.weight_decay() != 0;
            const float b1 = float(beta1), a1 = float(1 - beta1);
            const float b2 = float(beta2), a2 = float(1 - beta2);
            const float sqrtC2 = float(std::sqrt(correction2)), eps = float(o.eps());
            const float stepSize = float(o.lr() / correction1);
            float* w = p.data_ptr<float>();
            const float* g = p.grad().data_ptr<float>();
            float* m = s.exp_avg().data_ptr<float>();
            float* v = s.exp_avg_sq().data_ptr<float>();
            at::parallel_for(0, p.numel(), 32768, [&](int64_t begin, int64_t end) {
                for (int64_t i = begin; i < end; ++i) {
                    const float gi = g[i];
                    const float mi = m[i] * b1 + a1 * gi;
                    const float vi = v[i] * b2 + a2 * gi * gi;
                    m[i] = mi;
                    v[i] = vi;
                    const float wi = decays ? w[i] * decay : w[i];
                    w[i] = wi - stepSize * (mi / (std::sqrt(vi) / sqrtC2 + eps));
                }
            });
        }
    }
    return loss;
}

void clearGradients(torch::optim::Optimizer& optimizer) {
    for (auto& group : optimizer.param_groups())
        for (auto& p : group.params())
            p.mutable_grad().reset();
}

}  // namespace ls::nn
