// The CSV number codec (csv.cpp): a parser of plain pieces and a float formatter.
#pragma once

#include <cstdint>

namespace rnea {

int64_t csv_lines(const char* buf, int64_t len);
int64_t csv_parse_into(const char* buf, int64_t len, int32_t ncol, const int64_t* off,
                       const int64_t* step, double* out, int64_t rows, int32_t threads);
int64_t csv_parse(const char* buf, int64_t len, int32_t ncol, const int32_t* slot, double* out,
                  int64_t stride, int32_t threads);
int32_t csv_max_field(int32_t precision);
int64_t csv_format(const double* const* cols, const int64_t* strides, int32_t ncol, int64_t lo,
                   int64_t hi, char* out, int32_t threads, int32_t precision);

bool interleave(const double* const* cols, const int64_t* strides, int32_t k, int64_t rows,
                double* out);

}  // namespace rnea
