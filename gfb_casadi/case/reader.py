"""Reading case YAML safely: floats as in YAML 1.2 (``1.0e7``), duplicate keys, aliases
(``*name``, whose expansion can grow a 1 KB file into gigabytes) and merge keys (``<<``)
refused, the text's size and nesting bounded, and the line of each node for error
messages."""
from __future__ import annotations

import re

import yaml

from .checks import CaseError, join
from .schema.limits import MAX_CASE_BYTES




class _Loader(yaml.SafeLoader):
    """SafeLoader that reads 1.0e7 as a float (YAML 1.2) and rejects duplicate keys,
    aliases and merge keys."""

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            mark = self.peek_event().start_mark
            raise CaseError(f"line {mark.line + 1}", "YAML aliases (*name) are not allowed "
                                                     "in a case file: write the values out")
        return super().compose_node(parent, index)


_Loader.yaml_implicit_resolvers = {k: [r for r in v if r[0] != "tag:yaml.org,2002:float"]
                                   for k, v in yaml.SafeLoader.yaml_implicit_resolvers.items()}
_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
                 |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
                 |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
                 |[-+]?\.(?:inf|Inf|INF)
                 |\.(?:nan|NaN|NAN))$""", re.X),
    list("-+0123456789."))


def _construct_mapping(loader, node, deep=False):
    seen = set()
    for key_node, _ in node.value:
        if key_node.tag == "tag:yaml.org,2002:merge":
            raise CaseError(f"line {key_node.start_mark.line + 1}", "YAML merge keys (<<) "
                            "are not allowed in a case file: write the keys out")
        key = loader.construct_object(key_node, deep=deep)
        if key in seen:
            raise CaseError(f"line {key_node.start_mark.line + 1}", f"duplicate key '{key}'")
        seen.add(key)
    return yaml.SafeLoader.construct_mapping(loader, node, deep)


_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def read_yaml(text: str, source: str):
    """The YAML data of ``text``; a syntax error or duplicate key is a CaseError naming
    ``source`` and the line."""
    if len(text) > MAX_CASE_BYTES:
        raise CaseError(source, f"the case file has {len(text)} characters; at most "
                                f"{MAX_CASE_BYTES} (1 MiB)")
    try:
        return yaml.load(text, Loader=_Loader)
    except RecursionError:
        raise CaseError(source, "YAML nested too deeply") from None
    except CaseError as err:
        raise CaseError(f"{source}, {err.path}", err.message) from None
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f"{source}, line {mark.line + 1}" if mark is not None else source
        problem = getattr(err, "problem", None) or str(err).splitlines()[0]
        raise CaseError(where, f"YAML syntax error: {problem}") from None


def line_of(text, path):
    """Line number (from 1) of the YAML node at ``path``, or of its nearest parent."""
    lines = {}

    def walk(node, p):
        if isinstance(node, yaml.MappingNode):
            for key, value in node.value:
                q = join(p, key.value)
                lines[q] = key.start_mark.line + 1
                walk(value, q)
        elif isinstance(node, yaml.SequenceNode):
            for i, item in enumerate(node.value):
                lines[f"{p}[{i}]"] = item.start_mark.line + 1
                walk(item, f"{p}[{i}]")
    walk(yaml.compose(text, Loader=_Loader), "")
    while path:
        if path in lines:
            return lines[path]
        parent = re.sub(r"(\.?[^.\[\]]+|\[\d+\])$", "", path)   # drop the last part
        if parent == path:
            return None
        path = parent
    return None
