// rnea.io._csv: the nanobind bindings of the CSV number codec (csv.cpp).
//
// Every array is checked here, once per call (dtype, C-contiguity, length), so that the
// codec reads raw memory it understands; each call then releases the GIL.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "csv.hpp"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace nb = nanobind;
using namespace nb::literals;

namespace {

using In = nb::ndarray<nb::ro, nb::device::cpu>;
using Out = nb::ndarray<nb::device::cpu>;

// a is a C-contiguous array of T with `ndim` dimensions (the first `fixed` of them given).
template <class T, class A>
void check(const A& a, const char* name, size_t ndim, std::vector<int64_t> fixed = {}) {
    bool ok = a.dtype() == nb::dtype<T>() && a.ndim() == ndim;
    int64_t stride = 1;
    for (size_t d = a.ndim(); ok && d-- > 0;) {
        if (d < fixed.size() && int64_t(a.shape(d)) != fixed[d]) ok = false;
        if (a.shape(d) > 1 && a.stride(d) != stride) ok = false;
        stride *= int64_t(a.shape(d));
    }
    if (!ok)
        throw std::invalid_argument(std::string("rnea.io._csv: ") + name +
                                    " must be a C-contiguous " +
                                    (std::is_same_v<T, double>  ? "float64"
                                     : sizeof(T) == 8 ? "int64"
                                     : sizeof(T) == 4 ? "int32"
                                                      : "uint8") +
                                    " array of " + std::to_string(ndim) + " dimension(s)" +
                                    (fixed.empty() ? "" : ", the first of " +
                                                              std::to_string(fixed[0])));
}

// a is a 1-D float64 array of at least `rows` values, of any stride (a column of a 2-D
// array): its stride in values.
int64_t column_stride(const In& a, int64_t rows) {
    if (a.dtype() != nb::dtype<double>() || a.ndim() != 1)
        throw std::invalid_argument("rnea.io._csv: a column must be a 1-D float64 array");
    if (int64_t(a.shape(0)) < rows)
        throw std::invalid_argument("rnea.io._csv: a column is shorter than hi");
    return int64_t(a.stride(0));
}

int threads_arg(int threads) {
    if (threads < 1) throw std::invalid_argument("rnea.io._csv: threads must be at least 1");
    return threads;
}

}  // namespace

NB_MODULE(_csv, m) {
    m.doc() = "rnea's CSV number codec: a parser of plain pieces and a float formatter";

    m.def("csv_lines",
          [](In buf) {
              check<uint8_t>(buf, "buf", 1);
              return rnea::csv_lines(static_cast<const char*>(buf.data()), buf.shape(0));
          },
          "buf"_a, "Lines in buf (uint8): the newlines, plus one for a last line without its own.");

    m.def("csv_parse",
          [](In buf, int ncol, In slot, Out out, int threads) {
              check<uint8_t>(buf, "buf", 1);
              check<int32_t>(slot, "slot", 1, {ncol});
              check<double>(out, "out", 2);
              const int64_t rows = out.shape(1);
              const int32_t* s = static_cast<const int32_t*>(slot.data());
              for (int j = 0; j < ncol; ++j)
                  if (s[j] >= int64_t(out.shape(0)))
                      throw std::invalid_argument("rnea.io._csv: slot beyond out's rows");
              threads = threads_arg(threads);
              nb::gil_scoped_release release;
              return rnea::csv_parse(static_cast<const char*>(buf.data()), buf.shape(0), ncol, s,
                                     static_cast<double*>(out.data()), rows, threads);
          },
          "buf"_a, "ncol"_a, "slot"_a, "out"_a, "threads"_a,
          "Parse the whole data lines buf (uint8) of ncol fields into out (k, csv_lines(buf)),\n"
          "field j into row slot[j] (int32, -1: skipped); the rows parsed, or -1 when the\n"
          "piece is not plain (quotes, spaces, blank lines, nan, ragged lines...).");

    m.def("csv_parse_into",
          [](In buf, int ncol, In offset, In step, Out out, int64_t rows, int threads) {
              check<uint8_t>(buf, "buf", 1);
              check<int64_t>(offset, "offset", 1, {ncol});
              check<int64_t>(step, "step", 1, {ncol});
              check<double>(out, "out", 1);
              if (rows < 0) throw std::invalid_argument("rnea.io._csv: rows must be >= 0");
              const int64_t* o = static_cast<const int64_t*>(offset.data());
              const int64_t* st = static_cast<const int64_t*>(step.data());
              const int64_t size = int64_t(out.shape(0));
              for (int j = 0; j < ncol && rows > 0; ++j)
                  if (o[j] >= 0 && (st[j] < 0 || o[j] + (rows - 1) * st[j] >= size))
                      throw std::invalid_argument("rnea.io._csv: a field's values beyond out");
              threads = threads_arg(threads);
              nb::gil_scoped_release release;
              return rnea::csv_parse_into(static_cast<const char*>(buf.data()), buf.shape(0),
                                          ncol, o, st, static_cast<double*>(out.data()), rows,
                                          threads);
          },
          "buf"_a, "ncol"_a, "offset"_a, "step"_a, "out"_a, "rows"_a, "threads"_a,
          "Parse the rows = csv_lines(buf) whole data lines buf (uint8) of ncol fields into\n"
          "out (float64, 1-D), field j of line r at out[offset[j] + r * step[j]] (int64;\n"
          "offset -1: skipped); the rows parsed, or -1 when the piece is not plain.");

    m.def("keep_freed_memory",
          [](int64_t mmap_threshold, int64_t trim_threshold) {
#if defined(M_MMAP_THRESHOLD) && defined(M_TRIM_THRESHOLD)
              return mallopt(M_MMAP_THRESHOLD, int(mmap_threshold)) == 1 &&
                     mallopt(M_TRIM_THRESHOLD, int(trim_threshold)) == 1;
#else
              (void)mmap_threshold;
              (void)trim_threshold;
              return false;
#endif
          },
          "mmap_threshold"_a, "trim_threshold"_a,
          "glibc's malloc told to serve blocks below mmap_threshold bytes from its heap and\n"
          "to keep up to trim_threshold bytes freed at its top (mallopt); False elsewhere.");

    m.def("interleave",
          [](nb::sequence columns, Out out) {
              check<double>(out, "out", 2);
              const int64_t rows = int64_t(out.shape(0));
              std::vector<In> keep;
              std::vector<const double*> cols;
              std::vector<int64_t> strides;
              for (nb::handle h : columns) {
                  In c = nb::cast<In>(h);
                  strides.push_back(column_stride(c, rows));
                  cols.push_back(static_cast<const double*>(c.data()));
                  keep.push_back(c);
              }
              if (int64_t(cols.size()) != int64_t(out.shape(1)))
                  throw std::invalid_argument("rnea.io._csv: out must have a column per column");
              nb::gil_scoped_release release;
              return rnea::interleave(cols.data(), strides.data(), int32_t(cols.size()), rows,
                                      static_cast<double*>(out.data()));
          },
          "columns"_a, "out"_a,
          "The float64 columns (1-D, any stride, at least out's rows) as the rows of out\n"
          "(float64, C-contiguous (rows, len(columns))); True when every value is finite.");

    m.def("csv_max_field", &rnea::csv_max_field, "precision"_a,
          "Bytes a value takes at most in csv_format, with its separator (precision 0: shortest).");

    m.def("csv_format",
          [](nb::sequence columns, int64_t lo, int64_t hi, Out out, int threads, int precision) {
              std::vector<In> keep;
              std::vector<const double*> cols;
              std::vector<int64_t> strides;
              for (nb::handle h : columns) {
                  In c = nb::cast<In>(h);
                  strides.push_back(column_stride(c, hi));
                  cols.push_back(static_cast<const double*>(c.data()));
                  keep.push_back(c);
              }
              check<uint8_t>(out, "out", 1);
              if (precision < 0 || precision > 100)
                  throw std::invalid_argument("rnea.io._csv: precision must be 0..100");
              if (lo < 0 || hi < lo) throw std::invalid_argument("rnea.io._csv: bad row range");
              const int64_t ncol = int64_t(cols.size());
              if ((hi - lo) * ncol * rnea::csv_max_field(precision) > int64_t(out.shape(0)))
                  throw std::invalid_argument("rnea.io._csv: the format buffer is too small");
              threads = threads_arg(threads);
              nb::gil_scoped_release release;
              return rnea::csv_format(cols.data(), strides.data(), int32_t(ncol), lo, hi,
                                      static_cast<char*>(out.data()), threads, precision);
          },
          "columns"_a, "lo"_a, "hi"_a, "out"_a, "threads"_a, "precision"_a = 0,
          "Rows lo..hi-1 of the float64 columns (1-D, any stride) as CSV lines (LF) into out\n"
          "(uint8, of at least (hi - lo) * len(columns) * csv_max_field(precision) bytes); the\n"
          "bytes written. precision 0: shortest round trip laid out as polars does; else\n"
          "%.<precision>g.");
}
