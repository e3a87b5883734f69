"""Reading text files: UTF-8 only, and YAML without duplicate keys.

- :func:`decode_utf8`: the text of a file, or one line naming the line of the first
  byte that is not UTF-8;
- :class:`UniqueKeyLoader`: ``yaml.SafeLoader`` that refuses a key given twice in one
  mapping (:class:`DuplicateKeyError`, marked with the line and column of the second
  one) instead of keeping the last.
"""
from __future__ import annotations

import yaml

__all__ = ["DuplicateKeyError", "UniqueKeyLoader", "decode_utf8"]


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


class DuplicateKeyError(yaml.MarkedYAMLError):
    """A mapping gives the same key twice."""


class UniqueKeyLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that refuses a key given twice in one mapping (no last-one-wins)."""

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            first_line = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue
                key = self.construct_object(key_node, deep=True)
                try:
                    hash(key)
                except TypeError:
                    continue
                if key in first_line:
                    raise DuplicateKeyError(
                        problem=f"duplicate key '{key}' (first given on line {first_line[key] + 1})",
                        problem_mark=key_node.start_mark)
                first_line[key] = key_node.start_mark.line
        return super().construct_mapping(node, deep=deep)


class YamlProblem(Exception):
    """Why a YAML text could not be read: where (1-based line and column, or None) and what.

    ``duplicate`` tells a key given twice from a syntax error, so that each file kind
    can word its one-line message as its format prescribes.
    """

    def __init__(self, line: int | None, column: int | None, problem: str, duplicate: bool):
        super().__init__(problem)
        self.line, self.column, self.problem, self.duplicate = line, column, problem, duplicate
