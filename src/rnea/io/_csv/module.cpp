// rnea.io._csv: the nanobind bindings of the CSV number codec (csv.cpp).
//
// Every array is checked here, once per call (dtype, C-contiguity, length), so that the
// codec reads raw memory it understands; each call then releases the GIL.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "csv.hpp"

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
                                    (sizeof(T) == 8   ? "float64"
                                     : sizeof(T) == 4 ? "int32"
                                                      : "uint8") +
                                    " array of " + std::to_string(ndim) + " dimension(s)" +
                                    (fixed.empty() ? "" : ", the first of " +
                                                              std::to_string(fixed[0])));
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

    m.def("csv_max_field", &rnea::csv_max_field, "precision"_a,
          "Bytes a value takes at most in csv_format, with its separator (precision 0: shortest).");

    m.def("csv_format",
          [](nb::sequence columns, int64_t lo, int64_t hi, Out out, int threads, int precision) {
              std::vector<In> keep;
              std::vector<const double*> cols;
              for (nb::handle h : columns) {
                  In c = nb::cast<In>(h);
                  check<double>(c, "a column", 1);
                  if (int64_t(c.shape(0)) < hi)
                      throw std::invalid_argument("rnea.io._csv: a column is shorter than hi");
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
              return rnea::csv_format(cols.data(), int32_t(ncol), lo, hi,
                                      static_cast<char*>(out.data()), threads, precision);
          },
          "columns"_a, "lo"_a, "hi"_a, "out"_a, "threads"_a, "precision"_a = 0,
          "Rows lo..hi-1 of the float64 columns as CSV lines (LF) into out (uint8, of at least\n"
          "(hi - lo) * len(columns) * csv_max_field(precision) bytes); the bytes written.\n"
          "precision 0: shortest round trip laid out as polars does; else %.<precision>g.");
}
