#include "render/adaptive.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace rt {

int adaptive_next(int done, int spp) {
    const int next = std::max(done + 1, 2 * done);
    return std::min(spp, next);
}

AdaptiveState::AdaptiveState(int width, int height)
    : sums(width, height),
      odd(width, height),
      active(std::size_t(width) * std::size_t(height), 1),
      samples(std::size_t(width) * std::size_t(height), 0),
      active_count(active.size()) {}

float one_step_radiance(float white, float gamma) { return std::pow(white / 255.0f, gamma); }

namespace {

// 3 x 5 pixel digits for the heat map's labels: five rows of three bits each.
constexpr std::uint16_t digit_rows[10][5] = {{7, 5, 5, 5, 7}, {2, 6, 2, 2, 7}, {7, 1, 7, 4, 7}, {7, 1, 7, 1, 7},
                                             {5, 5, 7, 1, 1}, {7, 4, 7, 1, 7}, {7, 4, 7, 5, 7}, {7, 1, 1, 1, 1},
                                             {7, 5, 7, 5, 7}, {7, 5, 7, 1, 7}};

// Draws text (digits only) with its top-left corner at (x, y); returns its width.
int draw_digits(Image& img, const std::string& text, int x, int y, const glm::vec3& color) {
    for (std::size_t i = 0; i < text.size(); ++i)
        for (int r = 0; r < 5; ++r)
            for (int c = 0; c < 3; ++c)
                if ((digit_rows[text[i] - '0'][r] >> (2 - c)) & 1) {
                    const int px = x + int(i) * 4 + c, py = y + r;
                    if (px >= 0 && px < img.width && py >= 0 && py < img.height) img.at(px, py) = color;
                }
    return int(text.size()) * 4 - 1;
}

}  // namespace

Image samples_heat_map(const std::vector<std::uint32_t>& samples, int width, int height, int spp) {
    static const glm::vec3 stops[] = {{0.0f, 0.0f, 0.02f},
                                      {0.34f, 0.06f, 0.43f},
                                      {0.73f, 0.2f, 0.33f},
                                      {0.97f, 0.55f, 0.04f},
                                      {0.99f, 0.99f, 0.64f}};  // after matplotlib's inferno
    auto color = [](float t) {                                 // t in [0, 1]
        t = std::clamp(t, 0.0f, 1.0f) * 4.0f;
        const int k = std::min(3, int(t));
        return stops[k] + (stops[k + 1] - stops[k]) * (t - float(k));
    };
    const bool legend = width >= heat_map_legend_min;
    Image out(width, height + (legend ? heat_map_legend : 0));
    const float top = std::log2(float(std::max(2, spp)));
    for (std::size_t i = 0; i < std::size_t(width) * std::size_t(height) && i < samples.size(); ++i)
        out.pixels[i] = color(std::log2(float(std::max(1u, samples[i]))) / top);
    if (legend) {
        // Below the map, on grey: "1", the bar on the same log scale, spp.
        const glm::vec3 grey(0.15f), white(1.0f);
        for (int y = height; y < out.height; ++y)
            for (int x = 0; x < width; ++x) out.at(x, y) = grey;
        const int y0 = height + 4;
        const std::string right = std::to_string(std::max(1, spp));
        const int x0 = 3 + draw_digits(out, "1", 3, y0, white) + 3;
        const int x1 = width - 3 - (int(right.size()) * 4 - 1) - 3;
        draw_digits(out, right, x1 + 3, y0, white);
        for (int x = x0; x < x1; ++x)
            for (int y = y0; y < y0 + 5; ++y) out.at(x, y) = color(float(x - x0) / float(std::max(1, x1 - 1 - x0)));
    }
    return out;
}

void adaptive_update(AdaptiveState& s, int done, float noise, float floor) {
    const int w = s.sums.width, h = s.sums.height;
    for (std::size_t i = 0; i < s.active.size(); ++i)
        if (s.active[i]) s.samples[i] = std::uint32_t(done);
    if (done < adaptive_min_samples || !(noise > 0.0f)) return;
    // Per-sample variance of each pixel from its half-buffers: n d^2, d the
    // half difference of the halves' means, averaged over the channels.
    std::vector<float> var(s.active.size(), 0.0f);
    for (std::size_t i = 0; i < var.size(); ++i) {
        const float n = float(s.samples[i]);
        if (n < 2.0f) continue;
        const float odd_n = std::floor(n / 2.0f), even_n = n - odd_n;
        const glm::vec3 odd = s.odd.pixels[i] / odd_n, even = (s.sums.pixels[i] - s.odd.pixels[i]) / even_n;
        const glm::vec3 d = (even - odd) * 0.5f;
        var[i] = n * (d.x * d.x + d.y * d.y + d.z * d.z) / 3.0f;
    }
    std::vector<std::uint8_t> next = s.active;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const std::size_t i = std::size_t(y) * std::size_t(w) + std::size_t(x);
            if (!s.active[i]) continue;
            float pooled = 0.0f;
            int count = 0;
            for (int yy = std::max(0, y - 1); yy <= std::min(h - 1, y + 1); ++yy)
                for (int xx = std::max(0, x - 1); xx <= std::min(w - 1, x + 1); ++xx) {
                    pooled += var[std::size_t(yy) * std::size_t(w) + std::size_t(xx)];
                    ++count;
                }
            const float error = std::sqrt(pooled / float(count) / float(done));
            const glm::vec3 mean = s.sums.pixels[i] / float(done);
            const float level = std::max((mean.x + mean.y + mean.z) / 3.0f, floor);
            if (error < noise * level) next[i] = 0;  // NaN: keeps sampling
        }
    s.active.swap(next);
    s.active_count = std::size_t(std::count(s.active.begin(), s.active.end(), std::uint8_t(1)));
}

}  // namespace rt
