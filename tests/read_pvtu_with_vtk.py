# SPDX-License-Identifier: AGPL-3.0-or-later
"""Reads a .pvtu with VTK's own vtkXMLPUnstructuredGridReader (what ParaView uses) and
prints what it found as JSON: pieces, cells, cell types, points, the scalar's name and
range, the total volume and the integral of the scalar (vtkIntegrateAttributes)."""
import json
import sys

import vtk

reader = vtk.vtkXMLPUnstructuredGridReader()
reader.SetFileName(sys.argv[1])
reader.Update()
grid = reader.GetOutput()
scalars = grid.GetPointData().GetScalars()
types = sorted({grid.GetCellType(i) for i in range(grid.GetNumberOfCells())})
integrate = vtk.vtkIntegrateAttributes()
integrate.SetInputData(grid)
integrate.Update()
out = integrate.GetOutput()
print(json.dumps({
    "pieces": reader.GetNumberOfPieces(),
    "cells": grid.GetNumberOfCells(),
    "cell_types": types,
    "points": grid.GetNumberOfPoints(),
    "scalar": scalars.GetName() if scalars else None,
    "range": list(scalars.GetRange()) if scalars else None,
    "volume": out.GetCellData().GetArray("Volume").GetValue(0),
    "integral": out.GetPointData().GetArray(scalars.GetName()).GetValue(0),
}))
