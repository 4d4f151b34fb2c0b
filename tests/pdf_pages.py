"""Helpers for tests that read a signed PDF's pages: where the visible signature block is, and what text lies under it."""

from __future__ import annotations

import io
import re
import subprocess
from pathlib import Path


def signature_rectangle(data: bytes) -> tuple[int, tuple[float, float, float, float], int]:
    """(1-based page, (x1, y1, x2, y2) in PDF points, end of the unsigned revision) of the one signature."""
    from pyhanko.pdf_utils.reader import PdfFileReader

    reader = PdfFileReader(io.BytesIO(data))
    signature = reader.embedded_signatures[0]
    field = signature.sig_field
    kids = [ref.idnum for ref in reader.root["/Pages"].raw_get("/Kids")]
    page = kids.index(field.raw_get("/P").idnum) + 1
    ax, ay, bx, by = (float(v) for v in field["/Rect"])
    unsigned_end = data.rfind(b"%%EOF", 0, signature.byte_range[1]) + len(b"%%EOF")
    return page, (min(ax, bx), min(ay, by), max(ax, bx), max(ay, by)), unsigned_end


def words_under_the_signature(pdf: Path, scratch: Path) -> tuple[int, list[str], int]:
    """(page, the words the report drew under the visible signature block, words read on that page).

    The page is read from the unsigned revision (the report as drawn, without the block on top) with
    poppler's ``pdftotext -bbox-layout``.
    """
    data = pdf.read_bytes()
    page, (x1, y1, x2, y2), unsigned_end = signature_rectangle(data)
    unsigned = scratch / "unsigned.pdf"
    unsigned.write_bytes(data[:unsigned_end])
    layout = subprocess.run(["pdftotext", "-f", str(page), "-l", str(page), "-bbox-layout", str(unsigned), "-"],
                            capture_output=True, text=True, check=True).stdout
    height = float(re.search(r'<page width="[\d.]+" height="([\d.]+)"', layout).group(1))
    words = re.findall(r'<word xMin="([\d.]+)" yMin="([\d.]+)" xMax="([\d.]+)" yMax="([\d.]+)">([^<]*)</word>', layout)
    # pdftotext measures y from the top of the page, PDF from the bottom
    covered = [text for wx1, wy1, wx2, wy2, text in words
               if float(wx1) < x2 and float(wx2) > x1 and height - float(wy2) < y2 and height - float(wy1) > y1]
    return page, covered, len(words)
