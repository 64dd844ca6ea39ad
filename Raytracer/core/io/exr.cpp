#include "io/exr.h"

#include <algorithm>
#include <cstring>
#include <exception>

#include <Iex.h>
#include <ImathBox.h>
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIO.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <half.h>

#include "base/error.h"

namespace rt {

namespace {

// OpenEXR writes through an OStream and reads through an IStream; these keep
// the bytes in memory (the file itself goes through AtomicFile).
class MemoryOut final : public Imf::OStream {
public:
    MemoryOut() : Imf::OStream("memory") {}
    void write(const char c[], int n) override {
        const std::size_t end = std::size_t(at_) + std::size_t(n);
        if (end > bytes.size()) bytes.resize(end);
        std::memcpy(bytes.data() + at_, c, std::size_t(n));
        at_ = end;
    }
    std::uint64_t tellp() override { return at_; }
    void seekp(std::uint64_t pos) override { at_ = pos; }
    std::vector<char> bytes;

private:
    std::uint64_t at_ = 0;
};

class MemoryIn final : public Imf::IStream {
public:
    explicit MemoryIn(const std::vector<char>& b) : Imf::IStream("memory"), bytes_(b) {}
    bool read(char c[], int n) override {
        if (n < 0 || at_ > bytes_.size() || bytes_.size() - at_ < std::size_t(n))
            throw IEX_NAMESPACE::InputExc("unexpected end of file");
        std::memcpy(c, bytes_.data() + at_, std::size_t(n));
        at_ += std::size_t(n);
        return at_ < bytes_.size();
    }
    std::uint64_t tellg() override { return at_; }
    void seekg(std::uint64_t pos) override { at_ = pos; }
    void clear() override {}

private:
    const std::vector<char>& bytes_;
    std::uint64_t at_ = 0;
};

const char* const channels[3] = {"R", "G", "B"};

}  // namespace

std::vector<char> encode_exr(const std::string& path, const Image& image, ExrPixel pixel) {
    try {
        Imf::Header header(image.width, image.height);
        const Imf::PixelType type = pixel == ExrPixel::Half ? Imf::HALF : Imf::FLOAT;
        for (const char* c : channels) header.channels().insert(c, Imf::Channel(type));
        header.compression() = Imf::ZIP_COMPRESSION;
        MemoryOut out;
        {
            Imf::OutputFile file(out, header);
            Imf::FrameBuffer fb;
            // OpenEXR writes each channel from a buffer of the file's type:
            // the floats themselves, or their nearest halves (Imath's
            // conversion rounds to nearest, ties to even).
            std::vector<Imath::half> halves;
            char* base = const_cast<char*>(reinterpret_cast<const char*>(image.pixels.data()));
            std::size_t size = sizeof(float);
            if (pixel == ExrPixel::Half) {
                halves.reserve(image.pixels.size() * 3);
                for (const glm::vec3& p : image.pixels)
                    for (int c = 0; c < 3; ++c) halves.emplace_back(p[c]);
                base = reinterpret_cast<char*>(halves.data());
                size = sizeof(Imath::half);
            }
            for (int c = 0; c < 3; ++c)
                fb.insert(channels[c], Imf::Slice(type, base + size * std::size_t(c), 3 * size,
                                                  3 * size * std::size_t(image.width)));
            file.setFrameBuffer(fb);
            file.writePixels(image.height);
        }  // the file's offset table is written as it closes
        return std::move(out.bytes);
    } catch (const std::exception& e) {
        throw InputError({path}, std::string("cannot encode the OpenEXR image: ") + e.what());
    }
}

Image decode_exr(const std::string& path, const std::vector<char>& bytes, std::uint64_t max_bytes) {
    try {
        MemoryIn in(bytes);
        Imf::InputFile file(in);
        const Imath::Box2i dw = file.header().dataWindow();
        const std::int64_t w = std::int64_t(dw.max.x) - dw.min.x + 1, h = std::int64_t(dw.max.y) - dw.min.y + 1;
        if (w < 1 || h < 1 || w > 1000000000 || h > 1000000000)
            throw InputError({path}, "the OpenEXR file's data window is empty or too large");
        for (const char* c : channels)
            if (!file.header().channels().findChannel(c))
                throw InputError(
                    {path}, std::string("the OpenEXR file has no channel '") + c + "' (this program reads R, G and B)");
        if (std::uint64_t(w) * std::uint64_t(h) * 12 > max_bytes)
            throw InputError({path}, "its " + std::to_string(w) + " x " + std::to_string(h) +
                                         " pixels are more than this program reads (" +
                                         std::to_string(max_bytes >> 20) + " MB at most)");
        Image img(static_cast<int>(w), static_cast<int>(h));
        Imf::FrameBuffer fb;
        char* base = reinterpret_cast<char*>(img.pixels.data());
        for (int c = 0; c < 3; ++c)
            fb.insert(channels[c], Imf::Slice::Make(Imf::FLOAT, base + 4 * c, dw, sizeof(glm::vec3),
                                                    sizeof(glm::vec3) * std::size_t(w)));
        file.setFrameBuffer(fb);
        file.readPixels(dw.min.y, dw.max.y);
        return img;
    } catch (const InputError&) {
        throw;
    } catch (const std::exception& e) {
        throw InputError({path}, std::string("not a readable OpenEXR file: ") + e.what());
    }
}

}  // namespace rt
