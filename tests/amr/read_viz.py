# Opens visualization files through ParaView's readers (run with pvpython) and prints, per file, one
# line "name key=value ...": cells, points, blanked cells (AMR: covered coarse cells), levels,
# timesteps (and their times) and the range of one array; .xmf files are read by both of ParaView's XDMF readers
# (the second line is "name@xdmf2 ..."). tests/amr/test_viz_paraview.cpp checks those numbers.
#   pvpython read_viz.py FILE:ARRAY [FILE:ARRAY ...]
import os
import sys

from paraview.simple import OpenDataFile, UpdatePipeline, XDMFReader
from vtkmodules.vtkCommonDataModel import vtkDataSetAttributes

BLANK = vtkDataSetAttributes.HIDDENCELL | vtkDataSetAttributes.REFINEDCELL


def blocks(data):
    if data.IsA("vtkCompositeDataSet"):
        it = data.NewIterator()
        it.InitTraversal()
        while not it.IsDoneWithTraversal():
            yield it.GetCurrentDataObject()
            it.GoToNextItem()
    else:
        yield data


def describe(path, array, xdmf2=False):
    reader = XDMFReader(FileNames=[path]) if xdmf2 else OpenDataFile(path)
    if reader is None:
        return "reader=none"
    times = list(getattr(reader, "TimestepValues", []) or [])
    if times:
        UpdatePipeline(time=times[-1], proxy=reader)
    else:
        UpdatePipeline(proxy=reader)
    # The builtin session's own output object (Fetch cannot move AMR data into a multiblock).
    data = reader.GetClientSideObject().GetOutputDataObject(0)
    cells = points = blanked = 0
    lo, hi = float("inf"), float("-inf")
    found = False
    for b in blocks(data):
        if b is None:
            continue
        cells += b.GetNumberOfCells()
        points += b.GetNumberOfPoints()
        ghosts = b.GetCellData().GetArray(vtkDataSetAttributes.GhostArrayName())
        if ghosts is not None:
            blanked += sum(1 for i in range(ghosts.GetNumberOfTuples()) if int(ghosts.GetValue(i)) & BLANK)
        a = b.GetCellData().GetArray(array) or b.GetPointData().GetArray(array)
        if a is not None:
            found = True
            r = a.GetRange(0)
            lo, hi = min(lo, r[0]), max(hi, r[1])
    levels = data.GetNumberOfLevels() if data.IsA("vtkOverlappingAMR") else 0
    out = "cells=%d points=%d blanked=%d levels=%d timesteps=%d" % (cells, points, blanked, levels, len(times))
    if times:
        out += " times=" + ",".join("%.17g" % t for t in times)
    if found:
        out += " range=%.17g,%.17g" % (lo, hi)
    return out


for spec in sys.argv[1:]:
    path, array = spec.rsplit(":", 1)
    print(os.path.basename(path), describe(path, array), flush=True)
    if path.endswith(".xmf"):  # also through the older XDMF2 reader ParaView offers
        print(os.path.basename(path) + "@xdmf2", describe(path, array, xdmf2=True), flush=True)
