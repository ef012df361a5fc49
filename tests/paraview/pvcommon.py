"""What the ParaView reader tests share: the readers they open, the scalar arrays they compare, VTK cell type
numbers, and the failure they raise."""

READERS = ("XDMFReader", "Xdmf3ReaderS", "Xdmf3ReaderT", "OpenDataFile")
SCALARS = ("rho_kg_m3", "p_Pa", "von_mises_Pa", "eps_p", "body")
VTK_VERTEX, VTK_POLY_VERTEX, VTK_POLY_LINE, VTK_TRIANGLE = 1, 2, 4, 5


class Failure(AssertionError):
    pass


def check(cond, msg):
    if not cond:
        raise Failure(msg)
