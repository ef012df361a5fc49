"""Run under pvpython: open one .xmf with a named ParaView reader and dump what the reader built.

    pvpython pv_dump.py READER FILE.xmf OUT.npz
READER: XDMFReader, Xdmf3ReaderS, Xdmf3ReaderT or OpenDataFile (ParaView's default choice).
OUT.npz holds, per time step k (in the reader's TimestepValues order):
  times                       the reader's time values
  k/<block>/points            point coordinates (n x 3)
  k/<block>/n_cells, k/<block>/cell_types, k/<block>/cell_sizes (points per cell),
  k/<block>/cell_points       the cells' point ids, concatenated in cell order
  k/<block>/array/<name>      point-data arrays (n x components), with "speed_m_s" = Calculator mag(v_m_s)
  component_names/<name>      the names ParaView gives the components of a multi-component point array
                              (e.g. XX, YY, ZZ, XY, YZ, XZ for 6 components)
with <block> "particles" (the leaf that carries the "body" array) or "tool" (a leaf without point data).
"""
import sys

import numpy as np
from paraview import servermanager as sm
from paraview import simple
from vtkmodules.util.numpy_support import vtk_to_numpy


def leaves(obj):
    if obj.IsA("vtkCompositeDataSet"):
        it = obj.NewIterator()
        it.InitTraversal()
        while not it.IsDoneWithTraversal():
            yield it.GetCurrentDataObject()
            it.GoToNextItem()
    else:
        yield obj


def main():
    reader_name, path, out = sys.argv[1:4]
    if reader_name == "OpenDataFile":
        r = simple.OpenDataFile(path)
    elif reader_name == "XDMFReader":
        r = simple.XDMFReader(FileNames=[path])
    else:
        r = getattr(simple, reader_name)(FileName=path)
    times = list(r.TimestepValues) if r.TimestepValues else [0.0]
    # Calculator on the vector: fails ("Undefined symbol") unless the reader made v_m_s a 3-vector
    calc = simple.Calculator(Input=r, Function="mag(v_m_s)", ResultArrayName="speed_m_s")
    d = {"times": np.asarray(times, float), "reader_class": np.asarray(r.GetXMLName())}
    r.UpdatePipeline(times[0])
    for name in r.PointData.keys():
        a = r.PointData[name]
        if a.GetNumberOfComponents() > 1:
            d["component_names/" + name] = np.asarray([a.GetComponentName(i) for i in range(a.GetNumberOfComponents())])
    for k, t in enumerate(times):
        calc.UpdatePipeline(t)
        obj = sm.Fetch(calc)
        tools = 0
        for leaf in leaves(obj):
            pd = leaf.GetPointData()
            names = [pd.GetArrayName(i) for i in range(pd.GetNumberOfArrays())]
            block = "particles" if "body" in names else "tool%d" % tools
            if block != "particles":
                tools += 1
            pre = "%d/%s/" % (k, block)
            pts = leaf.GetPoints()
            d[pre + "points"] = np.array(vtk_to_numpy(pts.GetData())) if pts is not None else np.zeros((0, 3))
            d[pre + "n_cells"] = np.asarray(leaf.GetNumberOfCells())
            nc = leaf.GetNumberOfCells()
            d[pre + "cell_types"] = np.asarray([leaf.GetCellType(i) for i in range(nc)])
            d[pre + "cell_sizes"] = np.asarray([leaf.GetCell(i).GetNumberOfPoints() for i in range(nc)])
            d[pre + "cell_points"] = np.asarray([leaf.GetCell(i).GetPointId(j) for i in range(nc)
                                                 for j in range(leaf.GetCell(i).GetNumberOfPoints())], dtype=np.int64)
            for nm in names:
                a = np.array(vtk_to_numpy(pd.GetArray(nm)))  # a copy: the VTK memory goes with the next Fetch
                d[pre + "array/" + nm] = a.reshape(a.shape[0], -1)
    np.savez(out, **d)
    print("pv_dump: %s %s: %d time steps" % (reader_name, path, len(times)))


main()
