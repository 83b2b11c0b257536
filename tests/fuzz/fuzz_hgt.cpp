// libFuzzer target for the SRTM .hgt reader (mms/terrain/srtm_hgt.hpp): any input must either
// decode to a valid grid or throw mms::Error; anything else (crash, other exception, sanitizer
// report) is a bug. Input layout: byte 0 selects the mode, the rest is the file.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "mms/terrain/srtm_hgt.hpp"

using namespace mms::terrain;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    if (size == 0) return 0;
    const std::uint8_t mode = data[0];
    const std::span<const unsigned char> body(data + 1, size - 1);
    try {
        switch (mode % 4) {
        case 0: { // real SRTM sizes from the length (almost always rejected: the length is wrong)
            (void)read_hgt(body, "N45E007.hgt");
            break;
        }
        case 1:
        case 2: { // small square tile sized from the length (a non-square length is rejected)
            HgtReadOptions o;
            o.voids = mode % 4 == 1 ? VoidPolicy::reject : VoidPolicy::fill;
            auto n = static_cast<int>(std::sqrt(static_cast<double>(body.size() / 2)));
            o.samples_per_side = n < 2 ? 2 : n;
            const HgtTile t = read_hgt(body, "S12W077.hgt", o);
            // Decoded: every height is finite, within int16, and re-encodes to the same bytes
            // unless voids were filled.
            for (float h : t.grid.heights())
                if (!std::isfinite(h) || h < -32768.0f || h > 32767.0f) __builtin_trap();
            if (t.voids.count == 0) {
                const auto bytes = encode_hgt(t.grid);
                if (bytes.size() != body.size() || !std::equal(bytes.begin(), bytes.end(), body.begin()))
                    __builtin_trap();
            }
            break;
        }
        default: { // the tile-name parser on arbitrary text
            const std::string name(reinterpret_cast<const char*>(body.data()), std::min<std::size_t>(body.size(), 24));
            const HgtTileId id = parse_hgt_tile_name(name);
            if (parse_hgt_tile_name(hgt_tile_name(id)) != id) __builtin_trap();
            break;
        }
        }
    } catch (const mms::Error&) {
        // Bad input, reported as it should be.
    }
    return 0;
}
