"""Full ROS 2 message definitions (``ros2msg`` schema text) from installed .msg files.

An MCAP ``ros2msg`` schema is the message's own ``.msg`` text followed by the
text of every message type it uses, each introduced by a line of 80 ``=``
and ``MSG: pkg/Type`` (the layout rosbag2 and Foxglove read)::

    std_msgs/Header header
    float64 x
    ================================================================================
    MSG: std_msgs/Header
    builtin_interfaces/Time stamp
    string frame_id
    ================================================================================
    MSG: builtin_interfaces/Time
    int32 sec
    uint32 nanosec

The ``.msg`` files are found under ``<prefix>/share/<pkg>/msg/`` for the
prefixes of ``AMENT_PREFIX_PATH`` (where colcon and the wheels install them).
"""
from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Iterable, List, Optional

SEPARATOR = '=' * 80

BUILTIN_TYPES = frozenset({
    'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16',
    'uint16', 'int32', 'uint32', 'int64', 'uint64', 'string', 'wstring',
})

_ARRAY_SUFFIX = re.compile(r'\[[^\]]*\]$')
_BOUNDED_STRING = re.compile(r'^(w?string)<=\d+$')


class MessageDefinitionError(LookupError):
    """A message type's .msg file could not be found."""


def ament_prefixes(env: Optional[dict] = None) -> List[Path]:
    """The install prefixes named by AMENT_PREFIX_PATH, in order."""
    env = os.environ if env is None else env
    return [Path(p) for p in env.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]


def normalise_type(type_name: str) -> str:
    """'pkg/msg/Type' or 'pkg/Type' -> 'pkg/msg/Type'."""
    parts = type_name.split('/')
    if len(parts) == 2:
        return f'{parts[0]}/msg/{parts[1]}'
    if len(parts) == 3 and parts[1] == 'msg':
        return type_name
    raise MessageDefinitionError(f"'{type_name}' is not a message type (expected pkg/msg/Type)")


def find_msg_file(type_name: str, prefixes: Iterable[Path]) -> Path:
    """Path of the .msg file of type_name under the first prefix that has it."""
    pkg, _, name = normalise_type(type_name).split('/')
    for prefix in prefixes:
        path = prefix / 'share' / pkg / 'msg' / f'{name}.msg'
        if path.is_file():
            return path
    raise MessageDefinitionError(
        f"no .msg file for '{type_name}' under AMENT_PREFIX_PATH "
        f"(looked for share/{pkg}/msg/{name}.msg)")


def field_types(msg_text: str, package: str) -> List[str]:
    """The non-builtin field types used by a .msg text, as 'pkg/msg/Type'."""
    found = []
    for line in msg_text.splitlines():
        line = line.split('#', 1)[0].strip()
        if not line:
            continue
        parts = line.split()
        if len(parts) < 2 or '=' in parts[1] or '=' in parts[0]:
            continue  # constants: "uint8 LEFT=0"
        base = _ARRAY_SUFFIX.sub('', parts[0])
        if base in BUILTIN_TYPES or _BOUNDED_STRING.match(base):
            continue
        if '/' not in base:
            base = f'{package}/{base}'
        found.append(normalise_type(base))
    return found


def message_definition(type_name: str, prefixes: Optional[Iterable[Path]] = None,
                       root_text: Optional[str] = None) -> str:
    """The full ros2msg schema text of type_name with every nested type, each once.

    ``root_text``: type_name's own .msg text, for a type whose package is not
    installed (its nested types are still read from the installed files).
    """
    prefixes = ament_prefixes() if prefixes is None else list(prefixes)
    root = normalise_type(type_name)
    main_text = (find_msg_file(root, prefixes).read_text(encoding='utf-8')
                 if root_text is None else root_text)
    blocks: List[str] = [main_text.rstrip('\n')]
    seen = {root}
    pending = field_types(main_text, root.split('/')[0])
    while pending:
        dep = pending.pop(0)
        if dep in seen:
            continue
        seen.add(dep)
        text = find_msg_file(dep, prefixes).read_text(encoding='utf-8')
        pkg, _, name = dep.split('/')
        blocks.append(f'{SEPARATOR}\nMSG: {pkg}/{name}\n{text.rstrip(chr(10))}')
        pending.extend(field_types(text, pkg))
    return '\n'.join(blocks) + '\n'
