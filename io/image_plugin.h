// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

// The C interface of the image plugin (io/image_oiio.cpp, built as the module
// image_oiio.so): OpenImageIO and the ~250 shared libraries it needs (OpenVDB, GDAL,
// Poppler, …) cost a process ~0.3 s to start and ~100 MiB resident before main(), so they
// are opened on the first image read or written, not at start (io/image_io.cpp). Every
// function returns 0 on success, or writes a one-line message into `error` (at most
// `errorSize` bytes with the terminating zero) and returns non-zero.

#include <cstddef>

extern "C" {

/// Whether OpenImageIO has a writer for `path`'s extension.
int tet_image_can_write(const char* path, char* error, size_t errorSize);
/// Encodes `width`·`height` pixels of `channels` floats in [0, 1] in the format of `path`'s
/// extension, as 8-bit values or (when `floatPixels`) as floats; channel 3, if there, is
/// premultiplied alpha; `attributeCount` named text attributes (`names`, `values`) go into
/// the file's metadata (a PNG text chunk, an EXR string attribute, a TIFF tag such as
/// ImageDescription: what OpenImageIO's writer for the format keeps). Where the format's
/// writer can encode in memory, `*bytes` is set to
/// the encoded file (`*size` bytes, released with tet_image_free()) and nothing is written:
/// the caller writes it and checks every write (OpenImageIO's PNG writer does not report a
/// failed one). Otherwise the writer writes `path` itself and `*bytes` is null.
int tet_image_write(const char* path, int width, int height, int channels, int floatPixels,
                    const float* pixels, int attributeCount, const char* const* names,
                    const char* const* values, unsigned char** bytes, size_t* size, char* error,
                    size_t errorSize);
/// Reads `path` as floats: sets the size and channel count and `*pixels`, an array of
/// width·height·channels floats to be released with tet_image_free().
int tet_image_read(const char* path, int* width, int* height, int* channels, float** pixels,
                   char* error, size_t errorSize);
/// Reads the text attribute `name` of the image `path`: `*value` is set to a zero-ended copy
/// (released with tet_image_free()), or to null when the image has no such attribute.
int tet_image_read_text(const char* path, const char* name, char** value, char* error,
                        size_t errorSize);
/// Renders the UTF-8 `text` with the font file `fontPath` at `pixelSize` pixels (OpenImageIO's
/// ImageBufAlgo::render_text, FreeType inside) as coverage in [0, 1]: `*coverage` holds
/// `*width`·`*height` floats, row 0 at the top (released with tet_image_free()); the pen
/// starts at (`*originX`, `*baselineY`) of that mask, the left end of the baseline.
int tet_image_render_text(const char* text, const char* fontPath, int pixelSize, int* width,
                          int* height, int* originX, int* baselineY, float** coverage,
                          char* error, size_t errorSize);
void tet_image_free(void* memory);
}
