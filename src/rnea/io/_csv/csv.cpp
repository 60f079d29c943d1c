// CSV numbers in and out for rnea's file jobs (bound in module.cpp as rnea.io._csv; used by
// rnea.io.codec).
//
// The conversions are two well-kept libraries', vendored in third_party/ with their
// licences: fast_float reads a number (correctly rounded, as std::from_chars), Dragonbox
// finds the shortest digits that read back to the same double (as std::to_chars, Ryu and
// polars do: the same digits); std::to_chars writes a number to a given precision. What
// is here is the CSV around them: fields split at commas, lines at LF or CRLF, and the
// layout polars gives a float; and, for the common short numbers, a reader of their
// digits in SSE registers ahead of fast_float's own Eisel-Lemire step (the same bits).
//
// The parser takes only the plain case: every line has exactly `ncol` fields, each wanted
// field is a decimal number ([-]digits[.digits][e[+-]digits], or starting with '.'), no
// quotes, no blank lines, no spaces, nothing out of range. On anything else it returns -1
// and the caller hands the piece to its general parser, which gives the same numbers or
// the error message. So this code never decides what is an error.
#include "csv.hpp"

#include <algorithm>
#include <cmath>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <system_error>
#include <thread>
#include <vector>

#if defined(__x86_64__) || defined(_M_X64)
#include <immintrin.h>
#endif
#if defined(_MSC_VER)
#include <intrin.h>
#endif

#include <dragonbox/dragonbox.h>
#include <fast_float/fast_float.h>

namespace {

// The trailing zero bits of x > 0.
inline int trailing_zeros(unsigned x) {
#if defined(__GNUC__) || defined(__clang__)
    return __builtin_ctz(x);
#elif defined(_MSC_VER)
    unsigned long i;
    _BitScanForward(&i, x);
    return int(i);
#else
    int n = 0;
    for (; !(x & 1); x >>= 1) ++n;
    return n;
#endif
}

// The SSE4.1 reader of short numbers, on x86-64 (chosen at run time).
#if (defined(__x86_64__) || defined(_M_X64)) && \
    (defined(__GNUC__) || defined(__clang__) || defined(_MSC_VER))
#define RNEA_CSV_SSE41 1
#if defined(__GNUC__) || defined(__clang__)
#define RNEA_SSE41 __attribute__((target("sse4.1")))
#else
#define RNEA_SSE41
#endif

// The bytes short_number may read from p on.
constexpr int64_t kNumberReach = 48;

constexpr uint64_t kPow10[18] = {1ull,
                                 10ull,
                                 100ull,
                                 1000ull,
                                 10000ull,
                                 100000ull,
                                 1000000ull,
                                 10000000ull,
                                 100000000ull,
                                 1000000000ull,
                                 10000000000ull,
                                 100000000000ull,
                                 1000000000000ull,
                                 10000000000000ull,
                                 100000000000000ull,
                                 1000000000000000ull,
                                 10000000000000000ull,
                                 100000000000000000ull};

// kAlign.m[k]: a byte shuffle that moves the first k bytes of 16 to the end, zeros before.
struct Align {
    alignas(16) uint8_t m[17][16];
};
constexpr Align make_align() {
    Align a{};
    for (int k = 0; k <= 16; ++k)
        for (int i = 0; i < 16; ++i) a.m[k][i] = i < 16 - k ? 0x80 : uint8_t(i - (16 - k));
    return a;
}
constexpr Align kAlign = make_align();

// A number of the common kind, [-]d[d].d...d with at most 17 digits after the point: its
// value, the correctly rounded double (fast_float's Eisel-Lemire step, which gives
// fast_float's bits), and the character after it; nullptr for any other (more digits
// before or after the point, an exponent, a rare Eisel-Lemire case), which fast_float
// then reads. Up to 16 digits after the point are found and converted at once in SSE
// registers, without a branch on how many there are, and the value always takes the
// Eisel-Lemire step, without Clinger's test of whether the digits fit a double's
// mantissa: measured numbers pass or fail both at random, and each mispredicted branch
// costs about as much as the conversion. Reads up to kNumberReach bytes from p.
RNEA_SSE41 inline const char* short_number(const char* p, double& value) {
    const bool negative = *p == '-';
    p += negative;
    uint64_t m = 0;
    int whole = 0;
    for (; whole < 3 && unsigned(uint8_t(p[whole])) - '0' <= 9; ++whole)
        m = m * 10 + (unsigned(uint8_t(p[whole])) - '0');
    if (whole == 0 || whole == 3) return nullptr;
    p += whole;
    int k = 0;
    if (*p == '.') {
        ++p;
        const __m128i d = _mm_sub_epi8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)),
                                       _mm_set1_epi8('0'));
        const __m128i digit = _mm_cmpeq_epi8(_mm_min_epu8(d, _mm_set1_epi8(9)), d);
        const unsigned other = unsigned(_mm_movemask_epi8(digit)) ^ 0xFFFFu;
        k = other ? trailing_zeros(other) : 16;
        // The k digits to the end of the register (zeros before), then pairs, quads and
        // the two eights, each step a multiply-add of neighbours.
        const __m128i r = _mm_shuffle_epi8(
            d, _mm_load_si128(reinterpret_cast<const __m128i*>(kAlign.m[k])));
        const __m128i pairs = _mm_maddubs_epi16(r, _mm_set1_epi16(0x010A));
        const __m128i quads = _mm_madd_epi16(pairs, _mm_set1_epi32(0x00010064));
        const __m128i eights =
            _mm_madd_epi16(_mm_packus_epi32(quads, quads), _mm_set1_epi32(0x00012710));
        const uint64_t f = uint64_t(uint32_t(_mm_cvtsi128_si32(eights))) * 100000000u +
                           uint32_t(_mm_extract_epi32(eights, 1));
        m = m * kPow10[k] + f;
        p += k;
        if (k == 16 && unsigned(uint8_t(*p)) - '0' <= 9) {  // a 17th digit
            m = m * 10 + (unsigned(uint8_t(*p)) - '0');
            ++k;
            ++p;
        }
    }
    const unsigned next = unsigned(uint8_t(*p));
    if (next - '0' <= 9 || (next | 0x20) == 'e') return nullptr;
    // At most 2 + 17 digits: m < 10^19 < 2^64.
    const fast_float::adjusted_mantissa am =
        fast_float::compute_float<fast_float::binary_format<double>>(-k, m);
    if (am.power2 < 0) return nullptr;
    fast_float::to_float(negative, am, value);
    return p;
}

// Whether this CPU has SSE4.1 (every x86-64 CPU since about 2008 has).
bool have_sse41() {
#if defined(__GNUC__) || defined(__clang__)
    return __builtin_cpu_supports("sse4.1");
#else
    int info[4];
    __cpuid(info, 1);
    return (info[2] >> 19) & 1;
#endif
}
#endif

// One line's fields into out[off[j] + row * step[j]] (off[j] < 0: the field skipped);
// returns the next line or nullptr. `Fast`: short_number reads the numbers it can.
template <bool Fast>
inline const char* parse_line(const char* p, const char* e, int32_t ncol, const int64_t* off,
                              const int64_t* step, double* out, int64_t row) {
    for (int32_t j = 0; j < ncol; ++j) {
        if (off[j] >= 0) {
            const char* s = p;
            if (s < e && *s == '-') ++s;
            if (s >= e || !((*s >= '0' && *s <= '9') || *s == '.')) return nullptr;
            double v;
            const char* after = nullptr;
#if RNEA_CSV_SSE41
            if (Fast && e - p >= kNumberReach) after = short_number(p, v);
#endif
            if (after == nullptr) {
                auto r = fast_float::from_chars(p, e, v, fast_float::chars_format::general);
                if (r.ec != std::errc()) return nullptr;
                after = r.ptr;
            }
            out[off[j] + row * step[j]] = v;
            p = after;
        } else {
            while (p < e && *p != ',' && *p != '\n' && *p != '\r') {
                if (*p == '"') return nullptr;
                ++p;
            }
        }
        if (j + 1 < ncol) {
            if (p >= e || *p != ',') return nullptr;
            ++p;
        }
    }
    if (p == e) return p;
    if (*p == '\r') ++p;
    if (p < e && *p == '\n') return p + 1;
    return nullptr;
}

// libc's memchr is vectorised; a line is some hundreds of bytes.
int64_t newlines(const char* p, const char* e) {
    int64_t n = 0;
    while (p < e && (p = static_cast<const char*>(memchr(p, '\n', e - p)))) {
        ++n;
        ++p;
    }
    return n;
}

template <bool Fast>
inline int64_t parse_lines(const char* p, const char* e, int32_t ncol, const int64_t* off,
                           const int64_t* step, double* out, int64_t row, int64_t last) {
    while (p < e) {
        if (row >= last) return -1;
        if (*p == '\n' || *p == '\r') return -1;  // a blank line: the general parser's case
        p = parse_line<Fast>(p, e, ncol, off, step, out, row);
        if (p == nullptr) return -1;
        ++row;
    }
    return row;
}

#if RNEA_CSV_SSE41
// parse_lines with short_number, compiled for SSE4.1 as a whole: short_number inlined
// into the loop (a call per number, its registers saved and restored, cost a third of
// the parse).
#if defined(__GNUC__) || defined(__clang__)
__attribute__((flatten))
#endif
RNEA_SSE41 int64_t parse_lines_sse41(const char* p, const char* e, int32_t ncol,
                                     const int64_t* off, const int64_t* step, double* out,
                                     int64_t row, int64_t last) {
    return parse_lines<true>(p, e, ncol, off, step, out, row, last);
}
#endif

int64_t parse_part(const char* p, const char* e, int32_t ncol, const int64_t* off,
                   const int64_t* step, double* out, int64_t row, int64_t last) {
#if RNEA_CSV_SSE41
    static const bool sse41 = have_sse41();
    if (sse41) return parse_lines_sse41(p, e, ncol, off, step, out, row, last);
#endif
    return parse_lines<false>(p, e, ncol, off, step, out, row, last);
}

}  // namespace

namespace rnea {

// Lines in buf[0:len): the newlines, plus one for a last line without its own.
int64_t csv_lines(const char* buf, int64_t len) {
    return newlines(buf, buf + len) + (len && buf[len - 1] != '\n');
}

// Parse buf[0:len) (whole data lines; the last may lack its newline) into `out`, field j
// of line r at out[off[j] + r * step[j]] (off[j] < 0: field skipped); `rows` is the
// number of lines, csv_lines(buf, len). Returns the number of rows (`rows`), or -1 when
// the piece is not of the plain kind above. `threads` parts are parsed side by side.
int64_t csv_parse_into(const char* buf, int64_t len, int32_t ncol, const int64_t* off,
                       const int64_t* step, double* out, int64_t rows, int32_t threads) {
    const char* e = buf + len;
    if (threads < 1) threads = 1;
    if (len < (int64_t(1) << 20)) threads = 1;
    std::vector<const char*> cut{buf};
    for (int32_t k = 1; k < threads; ++k) {
        const char* m = std::max(cut.back(), buf + len * k / threads);
        const char* nl = static_cast<const char*>(memchr(m, '\n', e - m));
        cut.push_back(nl ? nl + 1 : e);
    }
    cut.push_back(e);
    // Each part starts at the row after the lines before it (a blank line would shift
    // this, but any blank line sends the piece to the general parser anyway). The caller
    // has counted the lines (the room it made): the last part has the rest.
    std::vector<int64_t> first(threads + 1, 0), got(threads, 0);
    for (int32_t k = 0; k + 1 < threads; ++k)
        first[k + 1] = first[k] + newlines(cut[k], cut[k + 1]);
    first[threads] = rows;
    if (first[threads - 1] > rows) return -1;
    auto work = [&](int32_t k) {
        got[k] = parse_part(cut[k], cut[k + 1], ncol, off, step, out, first[k], first[k + 1]);
    };
    std::vector<std::thread> pool;
    for (int32_t k = 1; k < threads; ++k) pool.emplace_back(work, k);
    work(0);
    for (auto& t : pool) t.join();
    for (int32_t k = 0; k < threads; ++k)
        if (got[k] != first[k + 1]) return -1;
    return first[threads];
}

// csv_parse_into with field j in row slot[j] of out (k, stride): out[slot[j] * stride + row].
int64_t csv_parse(const char* buf, int64_t len, int32_t ncol, const int32_t* slot,
                  double* out, int64_t stride, int32_t threads) {
    std::vector<int64_t> off(ncol), step(ncol, 1);
    for (int32_t j = 0; j < ncol; ++j) off[j] = slot[j] >= 0 ? int64_t(slot[j]) * stride : -1;
    return csv_parse_into(buf, len, ncol, off.data(), step.data(), out, stride, threads);
}

}  // namespace rnea

namespace {

// The most a value takes, with its separator: "-d.dddddddddddddddde-308," is 25.
constexpr int32_t kMaxField = 26;

// Two decimal digits of each number below 100.
constexpr char kPairs[201] =
    "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
    "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
    "8081828384858687888990919293949596979899";

// The 8 decimal digits of x < 10^8, leading zeros included, at o: four independent
// 32-bit divisions (a 17-digit number divided by 100 eight times in a row would be one
// long chain of 64-bit multiplications).
inline void put_8_digits(uint32_t x, char* o) {
    const uint32_t a = x / 10000, b = x % 10000;
    std::memcpy(o, kPairs + 2 * (a / 100), 2);
    std::memcpy(o + 2, kPairs + 2 * (a % 100), 2);
    std::memcpy(o + 4, kPairs + 2 * (b / 100), 2);
    std::memcpy(o + 6, kPairs + 2 * (b % 100), 2);
}

// The decimal digits of 0 < x < 10^24 (a double's shortest significand has at most 17),
// ending at end; returns where they start.
inline char* put_digits(uint64_t x, char* end) {
    while (x >= 100000000) {
        end -= 8;
        put_8_digits(uint32_t(x % 100000000), end);
        x /= 100000000;
    }
    uint32_t y = uint32_t(x);
    while (y >= 100) {
        end -= 2;
        std::memcpy(end, kPairs + 2 * (y % 100), 2);
        y /= 100;
    }
    if (y >= 10) {
        end -= 2;
        std::memcpy(end, kPairs + 2 * y, 2);
    } else {
        *--end = char('0' + y);
    }
    return end;
}

// A float as polars writes it: the shortest digits that read back to the same double,
// positional with at least one decimal ("3.0", "0.00001") for decimal exponents -5..15,
// else scientific ("1e+16", "-2.5e-7"); "NaN", "inf", "-inf". Returns the end of the
// text; it may write up to kSlack bytes past o (fixed-size copies): the caller's
// buffer must have room for them.
constexpr int kSlack = 48;
inline char* put_float(char* o, double v) {
    if (v != v) {
        std::memcpy(o, "NaN", 3);
        return o + 3;
    }
    // Without a branch: the signs of measured values are a coin toss to the predictor.
    *o = '-';
    o += std::signbit(v);
    v = std::fabs(v);
    if (std::isinf(v)) {
        std::memcpy(o, "inf", 3);
        return o + 3;
    }
    if (v == 0.0) {
        std::memcpy(o, "0.0", 3);
        return o + 3;
    }
    // v = digits x 10^e10, the fewest digits (at most 17) and maybe zeros after them,
    // which Dragonbox is told to leave (dropping them from the text costs less than its
    // loop of divisions); s: the first digit, k: how many up to the last nonzero; exp: the
    // decimal exponent of the first. They are written to buf, then copied to o in fixed
    // sizes (as a loop of a variable length, the copy would be a call to memmove).
    const auto dec = jkj::dragonbox::to_decimal(v, jkj::dragonbox::policy::sign::ignore,
                                                jkj::dragonbox::policy::trailing_zero::ignore);
    char buf[48];
    std::memset(buf + 24, 0, 24);  // what the fixed-size copies read past the digits
    const char* s = put_digits(dec.significand, buf + 24);
    const char* end = buf + 24;
    while (end[-1] == '0') --end;  // stops at s: the first digit of v > 0 is not 0
    const int k = int(end - s);
    const int exp = dec.exponent + int(buf + 24 - s) - 1;
    if (exp >= 0 && exp < 16) {
        std::memcpy(o, s, 16);  // k <= 16 for an integer; else the exp + 1 before the point
        if (k <= exp + 1) {  // an integer: its digits, zeros, ".0"
            std::memset(o + k, '0', 16);
            o[exp + 1] = '.';
            o[exp + 2] = '0';
            return o + exp + 3;
        }
        o[exp + 1] = '.';
        std::memcpy(o + exp + 2, s + exp + 1, 16);  // the k - exp - 1 <= 16 after it
        return o + k + 1;
    }
    if (exp < 0 && exp >= -5) {
        std::memcpy(o, "0.000000", 8);  // "0." and the -exp - 1 <= 4 zeros
        std::memcpy(o + 1 - exp, s, 24);
        return o + 1 - exp + k;
    }
    o[0] = s[0];
    if (k > 1) {
        o[1] = '.';
        std::memcpy(o + 2, s + 1, 16);
        o += k + 1;
    } else {
        o += 1;
    }
    *o++ = 'e';
    *o++ = exp < 0 ? '-' : '+';
    int a = exp < 0 ? -exp : exp;  // no leading zero, as polars writes it
    if (a >= 100) *o++ = char('0' + a / 100);
    if (a >= 10) *o++ = char('0' + a / 10 % 10);
    *o++ = char('0' + a % 10);
    return o;
}

// A float as Python's "%.<precision>g" gives it ("nan", "inf", "-inf" included), which
// is what tables.format_columns writes: std::to_chars in its general format is printf's
// %g, correctly rounded, without the locale.
inline char* put_float_g(char* o, double v, int precision) {
    if (v != v) {
        std::memcpy(o, "nan", 3);
        return o + 3;
    }
    if (std::isinf(v)) {
        if (v < 0) *o++ = '-';
        std::memcpy(o, "inf", 3);
        return o + 3;
    }
    return std::to_chars(o, o + 64, v, std::chars_format::general, precision).ptr;
}

}  // namespace

namespace rnea {

int32_t csv_max_field(int32_t precision) {
    // "-0.0000" + the digits, or "-d." + the other digits + "e-308", and the separator.
    return precision > 0 ? std::max(kMaxField, precision + 10) : kMaxField;
}

// Rows lo..hi-1 of the `ncol` float64 columns cols[j] (row r at cols[j][r * strides[j]])
// as CSV lines (LF) into out, which
// has room for (hi - lo) * ncol * csv_max_field(precision) bytes; returns the bytes
// written. precision 0: the shortest round trip in polars' layout; else that many
// significant digits (%g). `threads` parts of the rows are formatted side by side, each
// where its rows would start if every value took the most room, and then moved up behind
// the part before.
int64_t csv_format(const double* const* cols, const int64_t* strides, int32_t ncol, int64_t lo,
                   int64_t hi, char* out, int32_t threads, int32_t precision) {
    if (threads < 1 || (hi - lo) * ncol < (int64_t(1) << 16)) threads = 1;
    const int64_t width = int64_t(ncol) * csv_max_field(precision);
    std::vector<int64_t> size(threads, 0);
    auto work = [&](int32_t k) {
        int64_t a = lo + (hi - lo) * k / threads, b = lo + (hi - lo) * (k + 1) / threads;
        char* o = out + (a - lo) * width;
        char* start = o;
        // put_float writes past its text: directly while there is room before the next
        // part (another thread's), through a copy near the end.
        const int64_t room = (b - lo) * width - kSlack;  // offsets into out
        for (int64_t r = a; r < b; ++r) {
            for (int32_t j = 0; j < ncol; ++j) {
                const double v = cols[j][r * strides[j]];
                if (precision > 0) {
                    o = put_float_g(o, v, precision);
                } else if (o - out <= room) {
                    o = put_float(o, v);
                } else {
                    char t[kMaxField + kSlack];
                    const char* e = put_float(t, v);
                    std::memcpy(o, t, e - t);
                    o += e - t;
                }
                *o++ = j + 1 < ncol ? ',' : '\n';
            }
        }
        size[k] = o - start;
    };
    std::vector<std::thread> pool;
    for (int32_t k = 1; k < threads; ++k) pool.emplace_back(work, k);
    work(0);
    for (auto& t : pool) t.join();
    int64_t n = size[0];
    for (int32_t k = 1; k < threads; ++k) {
        int64_t a = (hi - lo) * k / threads;
        std::memmove(out + n, out + a * width, size[k]);
        n += size[k];
    }
    return n;
}

// The `k` float64 columns cols[j] (row r at cols[j][r * strides[j]]) as the rows of the
// C-contiguous (rows, k) array out; true when every value is finite.
bool interleave(const double* const* cols, const int64_t* strides, int32_t k, int64_t rows,
                double* out) {
    bool finite = true;
    for (int64_t r = 0; r < rows; ++r) {
        double* o = out + r * k;
        for (int32_t j = 0; j < k; ++j) {
            const double v = cols[j][r * strides[j]];
            o[j] = v;
            uint64_t b;
            std::memcpy(&b, &v, 8);
            finite &= (b >> 52 & 0x7ff) != 0x7ff;  // an exponent of all ones: NaN or inf
        }
    }
    return finite;
}

}  // namespace rnea
