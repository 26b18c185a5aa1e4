#include <gtest/gtest.h>

#include <filesystem>

#include "core/base/npyarray.h"
#include "core/motion/l2ldataset.h"
#include "tests/testutil.h"

using namespace ls;

namespace {
L2LSplit makeSplit(int n, int frames = 64) {
    L2LSplit s;
    s.count = n;
    s.frames = frames;
    s.listener.resize(size_t(n) * size_t(frames) * 56);
    s.speaker.resize(size_t(n) * size_t(frames) * 56);
    s.audio.resize(size_t(n) * 4 * size_t(frames) * 128);
    for (size_t i = 0; i < s.listener.size(); ++i) {
        s.listener[i] = float(i % 97) * 0.01f;
        s.speaker[i] = -float(i % 89) * 0.01f;
    }
    for (size_t i = 0; i < s.audio.size(); ++i)
        s.audio[i] = float(i % 13);
    for (int i = 0; i < n * frames; ++i) {
        s.files.push_back("conv_000.wav");
        s.files.push_back("synthetic");
        s.files.push_back(std::to_string(i % frames));
    }
    return s;
}
}  // namespace

TEST(L2LDataset, WriteReadRoundTripWithReleasedShapes) {
    const std::string dir = test::scratchDir("l2l/conan");
    const L2LSplit s = makeSplit(3);
    ASSERT_TRUE(writeL2LSplit(dir, "train", s).ok());
    EXPECT_TRUE(isL2LChannelFolder(dir));
    auto faces = readNpy(dir + "/train/p0_list_faces_clean_deca.npy");
    ASSERT_TRUE(faces.ok());
    EXPECT_EQ(faces->shape, (std::vector<size_t>{3, 64, 184}));
    auto audio = readNpy(dir + "/train/p1_speak_audio_clean_deca.npy");
    EXPECT_EQ(audio->shape, (std::vector<size_t>{3, 256, 128}));
    auto files = readNpy(dir + "/train/p1_speak_files_clean_deca.npy");
    EXPECT_EQ(files->shape, (std::vector<size_t>{3, 64, 3}));

    auto back = readL2LSplit(dir, "train");
    ASSERT_TRUE(back.ok()) << back.error().message;
    EXPECT_EQ(back->count, 3);
    EXPECT_EQ(back->listener, s.listener);
    EXPECT_EQ(back->speaker, s.speaker);
    EXPECT_EQ(back->audio, s.audio);
    EXPECT_EQ(back->files, s.files);
    EXPECT_EQ(back->listenerSequence(2).frames(), 64);
}

// synth's window_frames: sequences of another length read back with it, and the paired arrays
// must agree with the listener's.
TEST(L2LDataset, SequencesOfAnotherLengthReadBack) {
    const std::string dir = test::scratchDir("l2l/long");
    const L2LSplit s = makeSplit(2, 128);
    ASSERT_TRUE(writeL2LSplit(dir, "train", s).ok());
    auto back = readL2LSplit(dir, "train");
    ASSERT_TRUE(back.ok()) << back.error().message;
    EXPECT_EQ(back->frames, 128);
    EXPECT_EQ(back->listener, s.listener);
    EXPECT_EQ(back->audio, s.audio);
    EXPECT_EQ(back->files, s.files);
    EXPECT_EQ(back->speakerSequence(1).frames(), 128);

    ASSERT_TRUE(writeNpy(dir + "/train/p1_speak_audio_clean_deca.npy",
                         NpyArray::fromFloats({2, 256, 128}, std::vector<float>(2 * 256 * 128)))
                    .ok());
    auto audio = readL2LSplit(dir, "train");
    ASSERT_FALSE(audio.ok());
    EXPECT_EQ(audio.error().code, ErrorCode::Shape);
    EXPECT_NE(audio.error().message.find("expected shape (N, 512, 128)"), std::string::npos)
        << audio.error().message;

    // A listener array of the wrong rank: no T to follow.
    ASSERT_TRUE(writeNpy(dir + "/train/p0_list_faces_clean_deca.npy",
                         NpyArray::fromFloats({2, 184}, std::vector<float>(2 * 184)))
                    .ok());
    auto rank = readL2LSplit(dir, "train");
    ASSERT_FALSE(rank.ok());
    EXPECT_NE(rank.error().message.find("expected shape (N, T, 184), found (2, 184)"),
              std::string::npos)
        << rank.error().message;
}

TEST(L2LDataset, FallonListensOnTheOtherSide) {
    EXPECT_EQ(defaultListenerSide("/data/fallon"), 1);
    EXPECT_EQ(defaultListenerSide("/data/fallon/"), 1);
    EXPECT_EQ(defaultListenerSide("/data/conan"), 0);
    const std::string dir = test::scratchDir("l2l/fallon");
    ASSERT_TRUE(writeL2LSplit(dir, "test", makeSplit(1), 1).ok());
    EXPECT_TRUE(std::filesystem::exists(dir + "/test/p1_list_faces_clean_deca.npy"));
    EXPECT_TRUE(std::filesystem::exists(dir + "/test/p0_speak_audio_clean_deca.npy"));
    EXPECT_TRUE(readL2LSplit(dir, "test").ok());
}

TEST(L2LDataset, BadFoldersGetNamedErrors) {
    const std::string dir = test::scratchDir("l2l/bad");
    auto missing = readL2LSplit(dir, "train");
    ASSERT_FALSE(missing.ok());
    EXPECT_EQ(missing.error().code, ErrorCode::NotFound);

    ASSERT_TRUE(writeL2LSplit(dir, "train", makeSplit(2)).ok());
    // Speaker file with a different row count than the listener file.
    ASSERT_TRUE(writeNpy(dir + "/train/p1_speak_faces_clean_deca.npy",
                         NpyArray::fromFloats({3, 64, 184}, std::vector<float>(3 * 64 * 184)))
                    .ok());
    auto mismatch = readL2LSplit(dir, "train");
    ASSERT_FALSE(mismatch.ok());
    EXPECT_EQ(mismatch.error().code, ErrorCode::Mismatch);
    EXPECT_NE(mismatch.error().message.find("p1_speak_faces"), std::string::npos);

    ASSERT_TRUE(writeNpy(dir + "/train/p1_speak_faces_clean_deca.npy",
                         NpyArray::fromFloats({2, 32, 184}, std::vector<float>(2 * 32 * 184)))
                    .ok());
    auto shape = readL2LSplit(dir, "train");
    ASSERT_FALSE(shape.ok());
    EXPECT_EQ(shape.error().code, ErrorCode::Shape);
    EXPECT_NE(shape.error().message.find("(2, 32, 184)"), std::string::npos);

    L2LSplit wrong = makeSplit(2);
    wrong.audio.pop_back();
    auto bad = writeL2LSplit(dir, "test", wrong);
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.error().message.find("audio"), std::string::npos);
}

TEST(L2LDataset, SeededSplitIsDeterministicAndDisjoint) {
    const SplitIndices a = seededSplit(100, 0.3, 11), b = seededSplit(100, 0.3, 11),
                       c = seededSplit(100, 0.3, 12);
    EXPECT_EQ(a.train, b.train);
    EXPECT_EQ(a.validation, b.validation);
    EXPECT_NE(a.validation, c.validation);
    EXPECT_EQ(a.validation.size(), 30u);
    EXPECT_EQ(a.train.size(), 70u);
    std::vector<int> all = a.train;
    all.insert(all.end(), a.validation.begin(), a.validation.end());
    std::sort(all.begin(), all.end());
    for (int i = 0; i < 100; ++i)
        EXPECT_EQ(all[size_t(i)], i);
}
