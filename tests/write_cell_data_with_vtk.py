#!/usr/bin/python3
# SPDX-License-Identifier: AGPL-3.0-or-later
"""Writes cell-data test files with VTK itself (Debian's python3-vtk9), and VTK's own
conversion of them to point data (vtkCellDataToPointData), for tests/cell_data_test.cpp.

usage: write_cell_data_with_vtk.py OUTDIR
Writes into OUTDIR a 7x6x5-point image (6x5x4 cells, spacing 0.5, 0.4, 0.3) whose only
array is the cell array "heat" (Float64, varied per cell) and the 3-component cell array
"flow", as:
  cells.vtu            an unstructured grid of voxels (type 11), XML binary
  cells.vtk            the same, legacy binary (version 5.1)
  cells.vts            a structured grid, XML binary
  cells_image.vtk      legacy STRUCTURED_POINTS
  cells_ctp.vtu        cells.vtu through vtkCellDataToPointData: the point arrays
                       "heat" and "flow", as VTK computes them
"""
import math
import os
import sys

import vtk


def cell_image():
    image = vtk.vtkImageData()
    image.SetDimensions(7, 6, 5)
    image.SetSpacing(0.5, 0.4, 0.3)
    image.SetOrigin(-1.0, 0.25, 2.0)
    heat = vtk.vtkDoubleArray()
    heat.SetName("heat")
    flow = vtk.vtkDoubleArray()
    flow.SetName("flow")
    flow.SetNumberOfComponents(3)
    for c in range(image.GetNumberOfCells()):
        heat.InsertNextValue(0.5 + 0.45 * math.sin(0.7 * c + 0.3) * math.cos(0.11 * c))
        flow.InsertNextTuple3(math.cos(0.3 * c), -0.5 + 0.01 * c, math.sin(0.2 * c))
    image.GetCellData().AddArray(heat)
    image.GetCellData().AddArray(flow)
    return image


def write(writer, data, out, name):
    """Writes `data` with `writer` in binary (XML: binary data mode) as OUT/NAME."""
    writer.SetInputData(data)
    if hasattr(writer, "SetDataModeToBinary"):
        writer.SetDataModeToBinary()
    else:
        writer.SetFileTypeToBinary()
    writer.SetFileName(os.path.join(out, name))
    assert writer.Write() == 1


def main(out):
    os.makedirs(out, exist_ok=True)
    image = cell_image()
    append = vtk.vtkAppendFilter()  # image → unstructured grid of voxels
    append.AddInputData(image)
    append.Update()
    grid = append.GetOutput()
    assert grid.GetCellType(0) == vtk.VTK_VOXEL

    write(vtk.vtkXMLUnstructuredGridWriter(), grid, out, "cells.vtu")
    write(vtk.vtkUnstructuredGridWriter(), grid, out, "cells.vtk")
    to_grid = vtk.vtkImageDataToPointSet()
    to_grid.SetInputData(image)
    to_grid.Update()
    write(vtk.vtkXMLStructuredGridWriter(), to_grid.GetOutput(), out, "cells.vts")
    write(vtk.vtkStructuredPointsWriter(), image, out, "cells_image.vtk")

    ctp = vtk.vtkCellDataToPointData()
    ctp.SetInputData(grid)
    ctp.Update()
    converted = ctp.GetOutput()
    assert converted.GetPointData().GetArray("heat").GetDataType() == vtk.VTK_DOUBLE
    write(vtk.vtkXMLUnstructuredGridWriter(), converted, out, "cells_ctp.vtu")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
