#!/usr/bin/env python3
"""Read a .vtp file with VTK's own reader (Debian's python3-vtk9) and print what it holds as
JSON: the TimeValue field, the points, the triangles and every point array, each value as
Python's repr writes it (17 significant digits: an exact round trip). Used by
tests/unit/io/test_vtk_writer.cpp to check capsim's appended-data files against an independent
reader.  Usage: vtp_to_json.py FILE.vtp"""
import json
import sys

try:
    from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
except ImportError:
    sys.exit("vtp_to_json.py: VTK's Python bindings are missing (scripts/setup.sh --test installs python3-vtk9)")


def tuples(array):
    return [list(array.GetTuple(i)) for i in range(array.GetNumberOfTuples())]


def main(path):
    reader = vtkXMLPolyDataReader()
    reader.SetFileName(path)
    reader.Update()
    if reader.GetErrorCode() != 0:
        sys.exit("vtp_to_json.py: VTK could not read " + path)
    poly = reader.GetOutput()
    polys = poly.GetPolys()
    ids = polys.GetConnectivityArray()
    offsets = polys.GetOffsetsArray()
    triangles = []
    for c in range(polys.GetNumberOfCells()):
        a, b = int(offsets.GetValue(c)), int(offsets.GetValue(c + 1))
        triangles.append([int(ids.GetValue(k)) for k in range(a, b)])
    fields = poly.GetFieldData()
    time = fields.GetArray("TimeValue")
    point_data = poly.GetPointData()
    out = {
        "time": time.GetTuple1(0) if time is not None else None,
        "points": tuples(poly.GetPoints().GetData()),
        "triangles": triangles,
        "point_data": {point_data.GetArrayName(i): tuples(point_data.GetArray(i))
                       for i in range(point_data.GetNumberOfArrays())},
    }
    json.dump(out, sys.stdout)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
