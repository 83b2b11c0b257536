// libFuzzer target for the ESRI ASCII grid reader (mms/terrain/esri_ascii.hpp): any input must
// either parse to a valid grid or throw mms::Error; anything else is a bug. A parsed grid must
// also survive write -> read unchanged. Byte 0 selects the void policy, the rest is the file.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string_view>

#include "mms/terrain/esri_ascii.hpp"

using namespace mms::terrain;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    if (size == 0) return 0;
    EsriAsciiReadOptions o;
    o.voids = (data[0] & 1) ? VoidPolicy::fill : VoidPolicy::reject;
    const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
    try {
        const EsriAsciiGrid a = read_esri_ascii(text, "fuzz.asc", o);
        if (a.grid.rows() < 2 || a.grid.cols() < 2) __builtin_trap();
        std::ostringstream os;
        write_esri_ascii(os, a.grid);
        const EsriAsciiGrid b = read_esri_ascii(std::string_view(os.str()), "roundtrip.asc");
        if (!(b.grid == a.grid)) __builtin_trap();
    } catch (const mms::Error&) {
        // Bad input, reported as it should be.
    }
    return 0;
}
