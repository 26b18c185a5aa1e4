// libFuzzer entry: a model bundle (.lsm: the npz layout, its meta JSON, the config in it and
// every tensor's name and shape) loads or gives an error for any bytes, never crashes.
// LS_WRITE_BUNDLE_SEED=<path> writes the committed seed (a bundle of a tiny config) and exits.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "core/model/modelbundle.h"

namespace {

ls::ModelConfig tinyConfig() {
    ls::ModelConfig c = ls::ModelConfig::studio();
    c.vq.layers = 1;
    c.vq.hidden = 16;
    c.vq.heads = 2;
    c.vq.ffn = 16;
    c.vq.codeDim = 8;
    c.vq.codebookSize = 8;
    c.predictor.speakerHidden = 8;
    c.predictor.speakerHeads = 2;
    c.predictor.speakerFfn = 8;
    c.predictor.speakerLayers = 1;
    c.predictor.fusionHidden = 8;
    c.predictor.fusionHeads = 2;
    c.predictor.fusionFfn = 8;
    c.predictor.fusionLayers = 1;
    return c;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    if (const char* seed = std::getenv("LS_WRITE_BUNDLE_SEED")) {
        const ls::Status s = ls::ModelBundle::create(tinyConfig(), 1)->save(seed);
        std::fprintf(stderr, "%s: %s\n", seed, s.ok() ? "written" : s.error().message.c_str());
        std::exit(s.ok() ? 0 : 1);
    }
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    (void)ls::ModelBundle::parse(data, size, "fuzz.lsm");
    return 0;
}
