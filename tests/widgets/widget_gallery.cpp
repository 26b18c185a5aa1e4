// widget-gallery: grabs every studio widget filled with realistic data (a synthetic
// conversation from core/synth for audio and motion, made-up tokens) under the studio's dark
// style, to <out>/widget-<name>.png. Usage: widget-gallery <out folder>. docs/images holds the
// committed result; rerun after changing a widget's look.

#include <QApplication>
#include <QDir>
#include <QElapsedTimer>
#include <QPainter>
#include <QRadialGradient>
#include <QVBoxLayout>

#include <cmath>
#include <cstdio>
#include <random>

#include "app/studio/studiostyle.h"
#include "core/synth/conversation.h"
#include "core/synth/synthconfig.h"
#include "tests/widgets/widgettestutil.h"
#include "widgets/common/timeaxis.h"
#include "widgets/plots/rollingpearson.h"
#include "widgets/plots/synchronyplots.h"
#include "widgets/timeline/probabilityheatmap.h"
#include "widgets/timeline/timelinepanel.h"
#include "widgets/timeline/tokentimeline.h"
#include "widgets/transport/transportbar.h"
#include "widgets/video/videoview.h"
#include "widgets/waveform/waveformview.h"

using namespace ls::widgets;

namespace {

// Stand-in for lip curvature until core/face is wired: smile minus lip press.
std::vector<double> smileSeries(const ls::MotionSequence& m) {
    std::vector<double> out(size_t(m.frames()));
    for (int t = 0; t < m.frames(); ++t)
        out[size_t(t)] = m.data()(t, ls::kSynthSmile) - 0.5 * m.data()(t, ls::kSynthLipPress);
    return out;
}

double pearson(const std::vector<double>& a, const std::vector<double>& b, int offset) {
    const int n = int(std::min(a.size(), b.size())) - offset;
    double ma = 0, mb = 0;
    for (int i = 0; i < n; ++i) {
        ma += a[size_t(i)];
        mb += b[size_t(i + offset)];
    }
    ma /= n;
    mb /= n;
    double sab = 0, saa = 0, sbb = 0;
    for (int i = 0; i < n; ++i) {
        const double x = a[size_t(i)] - ma, y = b[size_t(i + offset)] - mb;
        sab += x * y;
        saa += x * x;
        sbb += y * y;
    }
    return saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : 0.0;
}

// Made-up tokens with the texture of a real performance: runs of a code, a few popular codes,
// probabilities from confident to uncertain, some pins and hand edits, top-5 alternatives.
void makeTokens(int windows, std::vector<ls::TokenEntry>& tokens, WindowAlternatives& alts) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const int popular[] = {17, 42, 3, 118, 56, 91, 140, 7, 173, 64};
    tokens.assign(size_t(windows), {});
    alts.assign(size_t(windows), {});
    int code = 17;
    for (int k = 0; k < windows; ++k) {
        if (k > 0 && u(rng) > 0.55)
            code = u(rng) < 0.7 ? popular[int(u(rng) * 10)] : int(u(rng) * 200);
        std::vector<TokenAlternative> a;
        double mass = 0.35 + 0.55 * u(rng);
        a.push_back({code, float(mass)});
        for (int r = 1; r < 5; ++r) {
            int other = popular[int(u(rng) * 10)];
            while (std::any_of(a.begin(), a.end(),
                               [&](const TokenAlternative& t) { return t.code == other; }))
                other = (other + 13) % 200;
            const double p = (1.0 - mass) * (0.3 + 0.4 * u(rng));
            mass += p;
            a.push_back({other, float(p)});
        }
        std::sort(a.begin(), a.end(),
                  [](auto& x, auto& y) { return x.probability > y.probability; });
        ls::TokenEntry& t = tokens[size_t(k)];
        t.code = code;
        for (const auto& alt : a)
            if (alt.code == code)
                t.probability = alt.probability;
        t.seed = uint64_t(k) * 7919u;
        alts[size_t(k)] = a;
    }
    for (int k : {5, 6, 7, 19, 31})
        tokens[size_t(k)].pinned = true;
    tokens[19].origin = ls::TokenOrigin::Manual;
    tokens[6].origin = ls::TokenOrigin::Take;
}

// A stylised speaker frame (the gallery has no video file): backdrop, head, mouth open by the
// speaker's mouth-open coefficient at `frame`.
QImage speakerFrame(const ls::MotionSequence& speaker, int frame) {
    QImage img(640, 360, QImage::Format_RGB32);
    QPainter p(&img);
    p.setRenderHint(QPainter::Antialiasing);
    QLinearGradient bg(0, 0, 0, 360);
    bg.setColorAt(0, QColor(0x5a, 0x6b, 0x7a));
    bg.setColorAt(1, QColor(0x2a, 0x30, 0x38));
    p.fillRect(img.rect(), bg);
    p.setPen(Qt::NoPen);
    p.setBrush(QColor(0x3c, 0x44, 0x52));
    p.drawRoundedRect(QRectF(200, 250, 240, 160), 60, 60);  // shoulders
    QRadialGradient skin(QPointF(305, 150), 110);
    skin.setColorAt(0, QColor(0xe8, 0xc0, 0xa0));
    skin.setColorAt(1, QColor(0xb8, 0x8a, 0x6c));
    p.setBrush(skin);
    p.drawEllipse(QPointF(320, 165), 78, 98);
    p.setBrush(QColor(0x3a, 0x2a, 0x22));
    p.drawEllipse(QPointF(292, 150), 8, 5);
    p.drawEllipse(QPointF(348, 150), 8, 5);
    const double open = std::clamp(double(speaker.data()(frame, ls::kSynthMouthOpen)), 0.0, 1.5);
    p.setBrush(QColor(0x6a, 0x2a, 0x2a));
    p.drawEllipse(QPointF(320, 212), 22, 3 + 9 * open);
    return img;
}

bool save(QWidget* w, const QString& dir, const QString& name, QSize size) {
    return test::saveGrab(w, dir + "/widget-" + name + ".png", size);
}

}  // namespace

int main(int argc, char** argv) {
    QApplication app(argc, argv);
    ls::studio::applyStudioStyle(app);
    if (argc < 2) {
        std::fprintf(stderr, "usage: widget-gallery <out folder>\n");
        return 2;
    }
    const QString out = QString::fromLocal8Bit(argv[1]);
    QDir().mkpath(out);

    ls::SynthConfig config;
    config.conversationSeconds = 60.0;
    const ls::Conversation conv = ls::generateConversation(config, 3);
    const int frames = conv.speaker.frames();

    TimeAxis axis;
    axis.setFps(config.fps);
    axis.setFrameCount(frames);
    std::vector<ls::TokenEntry> tokens;
    WindowAlternatives alts;
    makeTokens(axis.windowCount(), tokens, alts);
    std::vector<int> chosen;
    for (const auto& t : tokens)
        chosen.push_back(t.code);

    bool ok = true;
    // The timeline panel zoomed to ~16 s, a selection, the playhead mid-view and a loop.
    {
        TimelinePanel panel(&axis);
        panel.waveform()->setAudio(conv.speakerAudio);
        panel.tokens()->setTokens(tokens);
        panel.tokens()->setAlternatives(alts);
        panel.heatmap()->setData(alts, chosen);
        axis.setVisibleRange(0, 480);
        axis.setSelectedWindows({12, 13, 14});
        axis.setPlayheadFrame(172);
        axis.setLoopRange(240, 300);
        ok &= save(&panel, out, "timeline", QSize(1400, 280));
        // Repaint cost of the whole panel at the widest zoom (every window on screen).
        axis.showAll();
        panel.show();
        QElapsedTimer timer;
        timer.start();
        for (int r = 0; r < 10; ++r)
            panel.grab();
        std::printf("timeline panel full repaint, %d windows on screen: %.1f ms\n",
                    axis.windowCount(), double(timer.nsecsElapsed()) / 1e6 / 10);
        panel.hide();
    }
    // The waveform alone over the whole minute (pauses flat).
    {
        axis.showAll();
        axis.clearSelection();
        axis.clearLoopRange();
        axis.setPlayheadFrame(372);
        WaveformView wave(&axis);
        wave.setAudio(conv.speakerAudio);
        ok &= save(&wave, out, "waveform", QSize(1400, 90));
    }
    // The token row close up: ids, probability bars, pins, selection.
    {
        axis.setVisibleRange(0, 288);  // 36 windows
        axis.setSelectedWindows({10, 11});
        axis.setPlayheadFrame(100);
        TokenTimeline row(&axis);
        row.setTokens(tokens);
        ok &= save(&row, out, "tokens", QSize(1400, 46));
        ProbabilityHeatmap map(&axis);
        map.setData(alts, chosen);
        ok &= save(&map, out, "heatmap", QSize(1400, 100));
    }
    {
        VideoView video;
        video.setImage(speakerFrame(conv.speaker, 372));
        video.setFrameNumber(372);
        ok &= save(&video, out, "video", QSize(560, 380));
    }
    {
        axis.setVisibleRange(0, 600);  // 20 s
        axis.setPlayheadFrame(372);
        SynchronyPlots plots(&axis);
        // The "generated" listener here is the corpus listener delayed a little; the corpus
        // listener itself is the ground truth.
        auto shift = [](std::vector<double> v, int by) {
            std::rotate(v.rbegin(), v.rbegin() + by, v.rend());
            return v;
        };
        const auto spSmile = smileSeries(conv.speaker), liSmile = smileSeries(conv.listener);
        const auto spNod = conv.speaker.pitchSeries(), liNod = conv.listener.pitchSeries();
        plots.setLipCurvature(spSmile, shift(liSmile, 4));
        plots.setNod(spNod, shift(liNod, 4));
        plots.setGroundTruth(liSmile, liNod);
        plots.setRollingPcc(rollingPearson(spSmile, shift(liSmile, 4), 60), 60,
                            QStringLiteral("lip curvature"));
        std::vector<double> curve;
        for (int lag = 0; lag <= 60; ++lag)
            curve.push_back(pearson(spSmile, shift(liSmile, 4), lag));
        plots.setTlcc(curve, QStringLiteral("lip curvature, speaker \u2192 listener"));
        ok &= save(&plots, out, "synchrony", QSize(1400, 440));

        // What a live edit costs: replacing every curve (figures, not asserts).
        for (int seconds : {60, 600}) {
            const int n = seconds * 30;
            std::vector<double> a(static_cast<size_t>(n)), b(static_cast<size_t>(n));
            for (int i = 0; i < n; ++i) {
                a[size_t(i)] = std::sin(i * 0.05);
                b[size_t(i)] = std::sin(i * 0.05 + 0.4 + 0.001 * i);
            }
            axis.setFrameCount(n);
            plots.show();
            QElapsedTimer timer;
            timer.start();
            const int reps = 10;
            for (int r = 0; r < reps; ++r) {
                b[size_t(r)] += 0.01;
                plots.setLipCurvature(a, b);
                plots.setNod(a, b);
                plots.setRollingPcc(rollingPearson(a, b, 60), 60);
                plots.setTlcc(curve);
                plots.repaint();
            }
            std::printf("synchrony update + repaint, %d s clip (%d frames): %.1f ms\n", seconds, n,
                        double(timer.nsecsElapsed()) / 1e6 / reps);
            plots.hide();
        }
        axis.setFrameCount(frames);
    }
    {
        TransportBar bar;
        bar.setFps(30);
        bar.setFrameCount(frames);
        bar.setPosition(372);
        bar.setSeed(7);
        bar.setTemperature(0.7);
        bar.setTopP(0.9);
        ok &= save(&bar, out, "transport", QSize(1400, 40));
    }
    return ok ? 0 : 1;
}
