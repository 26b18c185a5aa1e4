#pragma once

#include "core/model/modelconfig.h"

namespace ls::test {

// A studio config shrunk to train in seconds (tests of training, inspection, ...), with the
// given step budgets.
inline ModelConfig tinyModelConfig(int vqSteps, int predictorSteps, int validateEvery,
                                   int checkpointEvery) {
    ModelConfig c = ModelConfig::studio();
    c.vq.layers = 1;
    c.vq.hidden = 64;
    c.vq.heads = 2;
    c.vq.ffn = 64;
    c.vq.codeDim = 32;
    c.vq.codebookSize = 32;
    c.predictor.speakerHidden = 32;
    c.predictor.speakerHeads = 2;
    c.predictor.speakerFfn = 32;
    c.predictor.speakerLayers = 1;
    c.predictor.fusionHidden = 32;
    c.predictor.fusionHeads = 2;
    c.predictor.fusionFfn = 32;
    c.predictor.fusionLayers = 1;
    c.train.batchSize = 8;
    c.train.vqSteps = vqSteps;
    c.train.predictorSteps = predictorSteps;
    c.train.validateEvery = validateEvery;
    c.train.checkpointEvery = checkpointEvery;
    c.train.vqWarmupSteps = 10;
    c.train.predictorWarmupSteps = 10;
    return c;
}

}  // namespace ls::test
