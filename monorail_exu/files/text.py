"""Reading text files: UTF-8 only, with the line of the first byte that is not."""
from __future__ import annotations

__all__ = ["decode_utf8"]


def decode_utf8(data: bytes, label: str, error: type[Exception]) -> str:
    """Decode ``data`` as UTF-8 (an optional byte-order mark is dropped).

    Parameters
    ----------
    data : bytes
        The file's content.
    label : str
        The file's name as the message shows it.
    error : exception class
        Raised (with one line: ``label: line N: not UTF-8 text (reason)``) if
        ``data`` is not UTF-8.
    """
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise error(f"{label}: line {line}: not UTF-8 text ({exc.reason})") from None
