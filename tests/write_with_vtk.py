#!/usr/bin/python3
# SPDX-License-Identifier: AGPL-3.0-or-later
"""Writes test files with VTK itself (Debian's python3-vtk9), so that tetrender's readers
are checked against the files real VTK/ParaView write, not only against our own encoder.

usage: write_with_vtk.py BLUNTFIN.vts OUTDIR
       write_with_vtk.py --summary FILE.vtk   (prints what VTK reads from a legacy file:
           points cells tetra-cells scalar-name sum-of-scalars sum-of-coordinates)
Writes into OUTDIR:
  bluntfin_<mode>.vts      the grid re-written in every XML encoding VTK offers
  hexes_<mode>.vtu         the same grid as an unstructured grid of hexahedra (type 12)
  hexes_{ascii,binary}.vtk legacy unstructured (VTK 9 writes version 5.1 OFFSETS/CONNECTIVITY)
  grid_{ascii,binary}.vtk  legacy STRUCTURED_GRID
  wavelet_{ascii,binary}.vtk  legacy STRUCTURED_POINTS (vtkRTAnalyticSource, 21^3)
  voxels_<mode>.vtu        the wavelet as an unstructured grid of voxels (type 11)
"""
import os
import sys

import vtk


def xml_modes():
    for mode in ("ascii", "binary", "appended-raw", "appended-base64"):
        for zlib in (False, True):
            for header64 in (False, True):
                if mode == "ascii" and (zlib or header64):
                    continue
                yield mode, zlib, header64


def configure(writer, mode, zlib, header64, pieces=1):
    if mode == "ascii":
        writer.SetDataModeToAscii()
    elif mode == "binary":
        writer.SetDataModeToBinary()
    else:
        writer.SetDataModeToAppended()
        writer.SetEncodeAppendedData(mode == "appended-base64")
    if zlib:
        writer.SetCompressorTypeToZLib()
        writer.SetBlockSize(4096)  # several blocks per array
    else:
        writer.SetCompressorTypeToNone()
    writer.SetHeaderTypeToUInt64() if header64 else writer.SetHeaderTypeToUInt32()
    writer.SetNumberOfPieces(pieces)


def name(mode, zlib, header64):
    return mode + ("-zlib" if zlib else "") + ("-u64" if header64 else "-u32")


def read(reader, path):
    """Runs `reader` on `path`; VTK only logs a failed read, so exit non-zero here."""
    if not os.path.isfile(path):
        sys.exit("write_with_vtk.py: %s: no such file" % path)
    reader.SetFileName(path)
    reader.Update()
    grid = reader.GetOutput()
    if reader.GetErrorCode() != 0 or grid.GetNumberOfPoints() == 0:
        sys.exit("write_with_vtk.py: VTK could not read %s (error code %d, %d points)"
                 % (path, reader.GetErrorCode(), grid.GetNumberOfPoints()))
    return grid


def summary(path):
    grid = read(vtk.vtkUnstructuredGridReader(), path)
    scalars = grid.GetPointData().GetScalars()
    tetra = sum(1 for c in range(grid.GetNumberOfCells()) if grid.GetCellType(c) == vtk.VTK_TETRA)
    total = sum(scalars.GetValue(i) for i in range(scalars.GetNumberOfTuples()))
    coords = sum(sum(grid.GetPoint(i)) for i in range(grid.GetNumberOfPoints()))
    print(grid.GetNumberOfPoints(), grid.GetNumberOfCells(), tetra, scalars.GetName(),
          repr(total), repr(coords))


def main():
    if sys.argv[1] == "--summary":
        summary(sys.argv[2])
        return
    source, out = sys.argv[1], sys.argv[2]
    os.makedirs(out, exist_ok=True)
    grid = read(vtk.vtkXMLStructuredGridReader(), source)

    hexes = vtk.vtkAppendFilter()
    hexes.AddInputData(grid)
    hexes.Update()

    wavelet = vtk.vtkRTAnalyticSource()
    wavelet.SetWholeExtent(-10, 10, -10, 10, -10, 10)
    wavelet.Update()
    image = wavelet.GetOutput()
    image.SetSpacing(0.5, 0.25, 2.0)
    image.SetOrigin(1.0, 2.0, 3.0)
    voxels = vtk.vtkAppendFilter()
    voxels.AddInputData(image)
    voxels.Update()

    for mode, zlib, header64 in xml_modes():
        tag = name(mode, zlib, header64)
        w = vtk.vtkXMLStructuredGridWriter()
        configure(w, mode, zlib, header64, pieces=1 if mode == "ascii" else 3)
        w.SetInputData(grid)
        w.SetFileName(os.path.join(out, "bluntfin_%s.vts" % tag))
        w.Write()
        for data, stem in ((hexes.GetOutput(), "hexes"), (voxels.GetOutput(), "voxels")):
            w = vtk.vtkXMLUnstructuredGridWriter()
            configure(w, mode, zlib, header64)
            w.SetInputData(data)
            w.SetFileName(os.path.join(out, "%s_%s.vtu" % (stem, tag)))
            w.Write()

    for binary in (False, True):
        kind = "binary" if binary else "ascii"
        for writer, data, stem in (
            (vtk.vtkUnstructuredGridWriter(), hexes.GetOutput(), "hexes"),
            (vtk.vtkStructuredGridWriter(), grid, "grid"),
            (vtk.vtkStructuredPointsWriter(), image, "wavelet"),
        ):
            writer.SetInputData(data)
            writer.SetFileTypeToBinary() if binary else writer.SetFileTypeToASCII()
            writer.SetFileName(os.path.join(out, "%s_%s.vtk" % (stem, kind)))
            writer.Write()


if __name__ == "__main__":
    main()
