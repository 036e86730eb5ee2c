"""YAML for files people write: a mapping key given twice and aliases are errors, errors fit on one line.

PyYAML's ``safe_load`` keeps the last of two equal keys without a word and expands aliases (a small file
can expand to gigabytes); :func:`load` refuses both. :class:`FileError` says what is wrong with a file in one
line, with its line and column where known; :func:`read_text` names a file that is not UTF-8 text.
"""

import pathlib

import yaml


class FileError(ValueError):
    """A file that cannot be read as YAML text; the message is one line."""


class _Loader(yaml.SafeLoader):
    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            mark = self.peek_event().start_mark
            raise yaml.composer.ComposerError(None, None, "aliases (*name) are not allowed", mark)
        return super().compose_node(parent, index)

    def construct_mapping(self, node, deep=False):
        seen = {}
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            try:
                first = seen.setdefault(key, key_node.start_mark)
            except TypeError:  # an unhashable key: the base class says so
                break
            if first is not key_node.start_mark:
                raise yaml.constructor.ConstructorError(
                    None, None, f"key {key!r} given twice (first on line {first.line + 1})", key_node.start_mark)
        return super().construct_mapping(node, deep)


def _one_line(exc):
    mark = getattr(exc, "problem_mark", None)
    where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark is not None else ""
    problem = getattr(exc, "problem", None) or str(exc)
    return where + " ".join(str(problem).split())


def load(text):
    """The YAML document ``text``; raises :class:`FileError` (one line) for invalid YAML, a key given twice
    or an alias."""
    try:
        return yaml.load(text, Loader=_Loader)  # noqa: S506 - a SafeLoader
    except yaml.YAMLError as exc:
        raise FileError(f"not valid YAML: {_one_line(exc)}") from None


def read_text(path, max_bytes):
    """The text of the file ``path`` (UTF-8, at most ``max_bytes``); raises :class:`FileError` saying why not."""
    path = pathlib.Path(path)
    try:
        size = path.stat().st_size
        if size > max_bytes:
            raise FileError(f"{size} bytes: larger than the {max_bytes} bytes such a file may have")
        data = path.read_bytes()
    except OSError as exc:
        raise FileError(exc.strerror or str(exc)) from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise FileError(f"not a text file (byte 0x{data[exc.start]:02x} at offset {exc.start} is not UTF-8)") from None
