#include "io/image_file.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <vector>

#include <zlib.h>

#include "base/error.h"
#include "base/parallel.h"
#include "io/atomic_file.h"
#include "io/input_file.h"

namespace rt {

namespace fs = std::filesystem;

namespace {

std::string extension(const std::string& path) {
    std::string e = fs::path(path).extension().string();
    std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return e;
}

// PNG (RFC 2083): 8-bit RGB rows, each with the "Sub" filter (a byte minus
// the same channel of the pixel to its left), in one zlib stream of raw
// deflate parts made in parallel: every part but the last ends in a sync
// flush (byte-aligned, not final), so their concatenation is one valid
// stream (as pigz makes it), and the Adler-32 of the whole is combined from
// the parts'. zlib level 1: a few times faster than stb's encoder, for a
// slightly larger file (docs/benchmarks.md, "Figures behind the code").
void put32(std::vector<unsigned char>& out, std::uint32_t v) {
    for (int s = 24; s >= 0; s -= 8) out.push_back((unsigned char)(v >> s));
}

void put_chunk(std::vector<unsigned char>& out, const char* type, const unsigned char* data, std::size_t n) {
    put32(out, std::uint32_t(n));
    const std::size_t at = out.size();
    out.insert(out.end(), type, type + 4);
    out.insert(out.end(), data, data + n);
    put32(out, std::uint32_t(crc32(crc32(0L, Z_NULL, 0), &out[at], uInt(n + 4))));
}

void write_png(AtomicFile& file, const std::string& target, const Image& img, const ToneMap& tm, int threads) {
    const std::size_t stride = std::size_t(img.width) * 3 + 1;  // filter byte, then RGB
    // The image must fit a PNG chunk (2^31 - 1 bytes); ours are at most 16384 x 16384.
    if (std::size_t(img.height) * stride > (std::size_t(1) << 31) - (std::size_t(1) << 24))
        throw InputError({target}, "image too large for one PNG chunk");
    std::vector<unsigned char> raw(std::size_t(img.height) * stride);
    const int parts = std::clamp(worker_count(threads), 1, std::max(1, img.height / 64));
    const auto np = std::size_t(parts);
    std::vector<std::vector<unsigned char>> packed(np);
    std::vector<uLong> adler(np);
    std::vector<int> failed(np, 0);
    std::vector<int> rows(np + 1);  // part k holds rows [rows[k], rows[k + 1])
    for (std::size_t k = 0; k <= np; ++k) rows[k] = int(std::int64_t(img.height) * std::int64_t(k) / parts);
    auto part = [&](int k) {
        const int y0 = rows[std::size_t(k)], y1 = rows[std::size_t(k) + 1];
        for (int y = y0; y < y1; ++y) {
            unsigned char* row = &raw[std::size_t(y) * stride];
            row[0] = 1;  // Sub
            for (int x = 0; x < img.width; ++x)
                for (int c = 0; c < 3; ++c) row[1 + 3 * std::size_t(x) + c] = encode_channel(img.at(x, y)[c], tm);
            for (std::size_t i = stride - 1; i >= 4; --i) row[i] = (unsigned char)(row[i] - row[i - 3]);
        }
        const unsigned char* in = &raw[std::size_t(y0) * stride];
        const std::size_t n = std::size_t(y1 - y0) * stride;
        adler[std::size_t(k)] = adler32(adler32(0L, Z_NULL, 0), in, uInt(n));
        z_stream z{};
        if (deflateInit2(&z, 1, Z_DEFLATED, -15, 8, Z_DEFAULT_STRATEGY) != Z_OK) {
            failed[std::size_t(k)] = 1;
            return;
        }
        std::vector<unsigned char>& out = packed[std::size_t(k)];
        out.resize(deflateBound(&z, uLong(n)) + 16);
        z.next_in = const_cast<Bytef*>(in);
        z.avail_in = uInt(n);
        z.next_out = out.data();
        z.avail_out = uInt(out.size());
        const int flush = k + 1 == parts ? Z_FINISH : Z_SYNC_FLUSH;
        const int r = deflate(&z, flush);
        failed[std::size_t(k)] = (flush == Z_FINISH ? r != Z_STREAM_END : r != Z_OK) || z.avail_in != 0;
        out.resize(out.size() - z.avail_out);
        deflateEnd(&z);
    };
    run_workers(parts, part);
    for (int f : failed)
        if (f) throw InputError({target}, "cannot encode the PNG image");

    std::vector<unsigned char> idat{0x78, 0x01};  // zlib header: deflate, 32 KiB window, fastest
    uLong sum = adler[0];
    for (int k = 0; k < parts; ++k) {
        idat.insert(idat.end(), packed[std::size_t(k)].begin(), packed[std::size_t(k)].end());
        if (k > 0)
            sum = adler32_combine(sum, adler[std::size_t(k)],
                                  z_off_t(std::size_t(rows[std::size_t(k) + 1] - rows[std::size_t(k)]) * stride));
    }
    put32(idat, std::uint32_t(sum));
    std::vector<unsigned char> png{0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    std::vector<unsigned char> ihdr;
    put32(ihdr, std::uint32_t(img.width));
    put32(ihdr, std::uint32_t(img.height));
    ihdr.insert(ihdr.end(), {8, 2, 0, 0, 0});  // 8 bits, RGB, deflate, adaptive filtering, no interlace
    put_chunk(png, "IHDR", ihdr.data(), ihdr.size());
    put_chunk(png, "IDAT", idat.data(), idat.size());
    put_chunk(png, "IEND", nullptr, 0);
    file.write(png.data(), png.size());
}

void write_pfm(AtomicFile& file, const Image& img) {
    const std::string header = "PF\n" + std::to_string(img.width) + ' ' + std::to_string(img.height) +
                               "\n-1\n";  // negative scale: little-endian
    file.write(header.data(), header.size());
    std::vector<float> row(std::size_t(img.width) * 3);
    for (int y = img.height - 1; y >= 0; --y) {
        for (int x = 0; x < img.width; ++x)
            for (int c = 0; c < 3; ++c) row[3 * std::size_t(x) + c] = img.at(x, y)[c];
        if constexpr (std::endian::native == std::endian::big)
            for (float& f : row) {
                const std::uint32_t u = std::bit_cast<std::uint32_t>(f);
                f = std::bit_cast<float>((u >> 24) | ((u >> 8) & 0xff00u) | ((u << 8) & 0xff0000u) | (u << 24));
            }
        file.write(row.data(), row.size() * sizeof(float));
    }
}

}  // namespace

bool exr_supported() { return RT_HAVE_OPENEXR != 0; }

bool supported_image_extension(const std::string& path) {
    const std::string e = extension(path);
    return e == ".png" || e == ".pfm" || (e == ".exr" && exr_supported());
}

void write_image(const std::string& path, const Image& image, const ToneMap& tm, const std::atomic<bool>* cancel,
                 int threads, [[maybe_unused]] ExrPixel exr) {
    const std::string e = extension(path);
    if (e == ".exr" && !exr_supported()) throw InputError({path}, no_exr_message);
    if (!supported_image_extension(path))
        throw InputError({path}, "unknown image extension '" + e + "'; allowed: .png, .pfm, .exr");
#if RT_HAVE_OPENEXR
    // Encoded before the file is created: a failure leaves nothing behind.
    if (e == ".exr") {
        const std::vector<char> bytes = encode_exr(path, image, exr);
        AtomicFile file(path, cancel);
        file.write(bytes.data(), bytes.size());
        file.commit();
        return;
    }
#endif
    AtomicFile file(path, cancel);
    if (e == ".png")
        write_png(file, path, image, tm, threads);
    else
        write_pfm(file, image);
    file.commit();
}

Image read_linear_image(const std::string& path, const std::atomic<bool>* cancel, std::uint64_t max_bytes) {
    const std::string e = extension(path);
    if (e == ".pfm") return read_pfm(path, cancel, max_bytes);
    if (e != ".exr") throw InputError({path}, "not a linear image: its name must end in .pfm or .exr");
#if RT_HAVE_OPENEXR
    InputFile in(path, "the OpenEXR file", cancel);
    // A compressed file is smaller than its pixels: a file larger than they
    // may be (plus its headers) is refused unread.
    if (max_bytes < UINT64_MAX - (1u << 20) && in.size() > max_bytes + (1u << 20))
        throw InputError({path}, "the file is larger than this program reads (" + std::to_string(max_bytes >> 20) +
                                     " MB of pixels at most)");
    std::vector<char> bytes(in.size());
    if (!in.read(bytes.data(), bytes.size())) {
        in.check();
        throw InputError({path}, "truncated OpenEXR file");
    }
    return decode_exr(path, bytes, max_bytes);
#else
    (void)cancel;
    (void)max_bytes;
    throw InputError({path}, no_exr_message);
#endif
}

Image read_pfm(const std::string& path, const std::atomic<bool>* cancel, std::uint64_t max_bytes) {
    InputFile in(path, "the PFM file", cancel);
    // The header: "PF", width, height and scale, separated by whitespace,
    // then one whitespace byte and the raster. Read byte by byte so its
    // length is known: the raster must fill the rest of the file exactly.
    std::string token[4];
    std::uint64_t header = 0;
    for (int k = 0; k < 4; ++k) {
        int c = in.sbumpc();
        ++header;
        while (c == ' ' || c == '\n' || c == '\r' || c == '\t') c = in.sbumpc(), ++header;
        while (c != EOF && !(c == ' ' || c == '\n' || c == '\r' || c == '\t') && token[k].size() < 32) {
            token[k] += char(c);
            c = in.sbumpc();
            ++header;
        }
        if (c == EOF) break;  // the last token's whitespace byte is counted in header
    }
    in.check();
    auto number = [](const std::string& t, double& v) {
        char* end = nullptr;
        v = std::strtod(t.c_str(), &end);
        return !t.empty() && *end == '\0' && std::isfinite(v);
    };
    double w = 0, h = 0, scale = 0;
    if (token[0] != "PF" || !number(token[1], w) || !number(token[2], h) || !number(token[3], scale) ||
        w != std::floor(w) || h != std::floor(h) || w < 1 || h < 1 || w > 1e9 || h > 1e9 || !(scale < 0.0))
        throw InputError({path},
                         "not a little-endian 3-channel PFM file (its header: 'PF', width, height, a negative scale)");
    const std::uint64_t raster = std::uint64_t(w) * std::uint64_t(h) * 12;
    if (in.size() < header || in.size() - header != raster)
        throw InputError(
            {path},
            "the file has " + std::to_string(in.size() < header ? 0 : in.size() - header) +
                " bytes after its header, where " + token[1] + " x " + token[2] + " pixels need " +
                std::to_string(raster) +
                (in.size() - header < raster ? " (truncated?)" : " (more than one whitespace byte after the header?)"));
    if (raster > max_bytes)
        throw InputError({path}, "its " + token[1] + " x " + token[2] + " pixels are more than this program reads (" +
                                     std::to_string(max_bytes >> 20) + " MB at most)");
    Image img(static_cast<int>(w), static_cast<int>(h));
    std::vector<float> row(std::size_t(w) * 3);
    for (int y = img.height - 1; y >= 0; --y) {
        if (!in.read(row.data(), row.size() * sizeof(float))) {
            in.check();
            throw InputError({path}, "truncated PFM file");
        }
        if constexpr (std::endian::native == std::endian::big)
            for (float& f : row) {
                const std::uint32_t u = std::bit_cast<std::uint32_t>(f);
                f = std::bit_cast<float>((u >> 24) | ((u >> 8) & 0xff00u) | ((u << 8) & 0xff0000u) | (u << 24));
            }
        for (int x = 0; x < img.width; ++x)
            img.at(x, y) = {row[3 * std::size_t(x)], row[3 * std::size_t(x) + 1], row[3 * std::size_t(x) + 2]};
    }
    return img;
}

}  // namespace rt
