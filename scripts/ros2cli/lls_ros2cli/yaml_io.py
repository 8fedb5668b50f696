"""ROS messages <-> YAML, with the behaviour of rosidl_runtime_py.

* ``message_to_yaml``: what ``ros2 topic echo`` prints (block style, fields in
  .msg order, nested messages as indented mappings, arrays as ``- item``
  lists, strings/arrays longer than ``truncate_length`` cut with ``...``).
* ``set_message_fields``: fill a message from the dict ``yaml.safe_load``
  gives for ``ros2 topic pub``. Stricter than rosidl_runtime_py where the
  latter silently coerces (``bool('false')`` is True there): a value that
  does not fit the field raises ``FieldError`` naming the dotted field path.
  ``header: auto`` and ``stamp: now`` are expanded as with the real tool.

The field types come from the classes' own introspection
(``get_fields_and_field_types()`` and ``SLOT_TYPES``).
"""
import array
from collections import OrderedDict
import sys

import yaml
from rosidl_parser import definition

from lls_ros2cli import msg_types

HEADER_TYPE = ('std_msgs', 'msg', 'Header')
TIME_TYPE = ('builtin_interfaces', 'msg', 'Time')

INTEGER_RANGES = {
    'int8': (-2**7, 2**7 - 1), 'uint8': (0, 2**8 - 1),
    'int16': (-2**15, 2**15 - 1), 'uint16': (0, 2**16 - 1),
    'int32': (-2**31, 2**31 - 1), 'uint32': (0, 2**32 - 1),
    'int64': (-2**63, 2**63 - 1), 'uint64': (0, 2**64 - 1),
    'short': (-2**15, 2**15 - 1), 'unsigned short': (0, 2**16 - 1),
    'long': (-2**31, 2**31 - 1), 'unsigned long': (0, 2**32 - 1),
    'long long': (-2**63, 2**63 - 1), 'unsigned long long': (0, 2**64 - 1),
}
FLOAT_TYPES = ('float', 'double', 'long double')


class FieldError(ValueError):
    """A YAML value that does not fit a message field."""

    def __init__(self, path, reason):
        super().__init__(f"Failed to populate field '{path}': {reason}")
        self.path = path
        self.reason = reason


class _OrderedDumper(yaml.SafeDumper):
    """A SafeDumper that writes OrderedDicts as plain mappings, keeping the order."""


_OrderedDumper.add_representer(
    OrderedDict, lambda dumper, data: dumper.represent_mapping(
        'tag:yaml.org,2002:map', data.items()))


def fields_and_slot_types(msg):
    """``[(field name, rosidl_parser type)]`` in .msg order."""
    return list(zip(msg.get_fields_and_field_types().keys(), msg.SLOT_TYPES))


# --------------------------------------------------------------- message -> YAML

def message_to_ordereddict(msg, *, truncate_length=None, no_arr=False, no_str=False):
    """An OrderedDict of plain Python values (the structure echo dumps)."""
    result = OrderedDict()
    for name, slot_type in fields_and_slot_types(msg):
        result[name] = _plain_value(
            getattr(msg, name), slot_type, truncate_length, no_arr, no_str)
    return result


def _abbreviated_array(value, slot_type):
    """What ``--no-arr`` prints in place of an array."""
    element = _type_label(slot_type.value_type)
    if isinstance(slot_type, definition.Array):
        return f'<array type: {element}[{slot_type.size}]>'
    if isinstance(slot_type, definition.BoundedSequence):
        return f'<sequence type: {element}[{slot_type.maximum_size}], length: {len(value)}>'
    return f'<sequence type: {element}, length: {len(value)}>'


def _type_label(value_type):
    if isinstance(value_type, definition.BasicType):
        return value_type.typename
    if isinstance(value_type, definition.AbstractString):
        return 'string'
    if isinstance(value_type, definition.AbstractWString):
        return 'wstring'
    if isinstance(value_type, definition.NamespacedType):
        return '/'.join(value_type.namespaced_name())
    return 'unknown'


def _plain_value(value, slot_type, truncate_length, no_arr, no_str):
    """Convert one field value (recursively) to YAML-friendly Python values."""
    if isinstance(value, bytes):
        text = ''.join(chr(c) for c in value)
        return _truncated_text(text, truncate_length)
    if isinstance(value, str):
        if no_str:
            return f'<string length: <{len(value)}>>'
        return _truncated_text(value, truncate_length)
    if isinstance(value, (list, tuple, array.array)) or _is_ndarray(value):
        if no_arr and slot_type is not None:
            return _abbreviated_array(value, slot_type)
        return _plain_sequence(value, truncate_length, no_arr, no_str)
    if type(value).__module__ == 'numpy' and hasattr(value, 'item'):
        return value.item()  # numpy scalar (from a fixed-size numeric array)
    if isinstance(value, (bool, int, float)):
        return value
    return message_to_ordereddict(
        value, truncate_length=truncate_length, no_arr=no_arr, no_str=no_str)


def _is_ndarray(value):
    return type(value).__name__ == 'ndarray' and hasattr(value, 'tolist')


def _truncated_text(text, truncate_length):
    if truncate_length is not None and len(text) > truncate_length:
        return text[:truncate_length] + '...'
    return text


def _plain_sequence(value, truncate_length, no_arr, no_str):
    items = list(value)
    cut = truncate_length is not None and len(items) > truncate_length
    if cut:
        items = items[:truncate_length]
    plain = [_plain_value(v, None, truncate_length, no_arr, no_str) for v in items]
    if cut:
        plain.append('...')
    return tuple(plain) if isinstance(value, tuple) else plain


def message_to_yaml(msg, *, truncate_length=None, no_arr=False, no_str=False,
                    flow_style=False):
    """The YAML text of ``msg`` (ends with a newline), as rosidl_runtime_py writes it."""
    return dump_yaml(
        message_to_ordereddict(
            msg, truncate_length=truncate_length, no_arr=no_arr, no_str=no_str),
        flow_style=flow_style)


def dump_yaml(data, flow_style=False):
    """yaml.dump with the settings of rosidl_runtime_py (no line wrapping, unicode)."""
    return yaml.dump(data, Dumper=_OrderedDumper, allow_unicode=True,
                     width=sys.maxsize, default_flow_style=flow_style)


# --------------------------------------------------------------- YAML -> message

def parse_yaml_values(text):
    """``yaml.safe_load`` of the pub argument; ValueError with a one-line reason."""
    try:
        values = yaml.safe_load(text)
    except yaml.YAMLError as error:
        reason = ' '.join(str(error).split())
        raise ValueError(f'The passed value is not valid YAML: {reason}') from None
    if values is None:
        return {}
    if not isinstance(values, dict):
        raise ValueError('The passed value needs to be a dictionary in YAML format')
    return values


def set_message_fields(msg, values, *, expand_header_auto=False, expand_time_now=False):
    """Set ``msg``'s fields from ``values``; return the 'now' timestamp setters.

    Each returned setter takes a ``builtin_interfaces/Time`` and stores it in
    a field given as ``auto`` (header) or ``now`` (time): call them before
    each publish. Raises FieldError naming the field on any mismatch.
    """
    setters = []
    options = (expand_header_auto, expand_time_now)
    _set_fields(msg, values, '', setters, options)
    return setters


def _set_fields(msg, values, prefix, setters, options):
    if not isinstance(values, dict):
        raise FieldError(prefix.rstrip('.') or '<message>',
                         f'expected a mapping of fields, got {_describe(values)}')
    slot_types = dict(fields_and_slot_types(msg))
    for name, value in values.items():
        path = f'{prefix}{name}'
        if name not in slot_types:
            raise FieldError(path, f"'{msg_types.type_name_of(msg)}' has no field '{name}'")
        if _expand_special(msg, name, slot_types[name], value, setters, options):
            continue
        converted = _convert(value, slot_types[name], path, setters, options)
        try:
            setattr(msg, name, converted)
        except (AssertionError, TypeError, ValueError) as error:
            raise FieldError(path, ' '.join(str(error).split()) or 'invalid value') from None


def _expand_special(msg, name, slot_type, value, setters, options):
    """Handle ``header: auto`` / ``stamp: now``; True when handled."""
    expand_header_auto, expand_time_now = options
    if not isinstance(slot_type, definition.NamespacedType):
        return False
    full_name = tuple(slot_type.namespaced_name())
    if value == 'auto' and expand_header_auto and full_name == HEADER_TYPE:
        header = getattr(msg, name)
        setters.append(lambda stamp, header=header: setattr(header, 'stamp', stamp))
        return True
    if value == 'now' and expand_time_now and full_name == TIME_TYPE:
        setters.append(lambda stamp, msg=msg, name=name: setattr(msg, name, stamp))
        return True
    return False


def _convert(value, slot_type, path, setters, options):
    """The Python value for one field of type ``slot_type`` from a YAML value."""
    if isinstance(slot_type, definition.AbstractNestedType):
        return _convert_sequence(value, slot_type, path, setters, options)
    if isinstance(slot_type, definition.NamespacedType):
        submsg = msg_types.class_of_namespaced_type(slot_type)()
        _set_fields(submsg, value, f'{path}.', setters, options)
        return submsg
    if isinstance(slot_type, (definition.AbstractString, definition.AbstractWString)):
        return _convert_string(value, path)
    if isinstance(slot_type, definition.BasicType):
        return _convert_basic(value, slot_type.typename, path)
    raise FieldError(path, f'unsupported field type {slot_type!r}')


def _convert_sequence(value, slot_type, path, setters, options):
    if isinstance(value, str) and _is_octet_like(slot_type.value_type):
        value = list(value.encode('latin-1', errors='strict'))
    if not isinstance(value, (list, tuple)):
        raise FieldError(path, f'expected a list, got {_describe(value)}')
    if isinstance(slot_type, definition.Array) and len(value) != slot_type.size:
        raise FieldError(path, f'expected exactly {slot_type.size} items, got {len(value)}')
    if isinstance(slot_type, definition.BoundedSequence) and len(value) > slot_type.maximum_size:
        raise FieldError(
            path, f'expected at most {slot_type.maximum_size} items, got {len(value)}')
    return [_convert(item, slot_type.value_type, f'{path}[{index}]', setters, options)
            for index, item in enumerate(value)]


def _is_octet_like(value_type):
    return isinstance(value_type, definition.BasicType) and value_type.typename in (
        'octet', 'uint8', 'char')


def _convert_string(value, path):
    if isinstance(value, str):
        return value
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return str(value)
    raise FieldError(path, f'expected a string, got {_describe(value)}')


def _convert_basic(value, typename, path):
    if typename == 'boolean':
        return _convert_bool(value, path)
    if typename in FLOAT_TYPES:
        return _convert_float(value, path)
    if typename == 'octet':
        return bytes([_convert_integer(_char_code(value), 'uint8', path)])
    if typename in ('char', 'wchar'):
        return _convert_char(value, path)
    if typename in INTEGER_RANGES:
        return _convert_integer(value, typename, path)
    raise FieldError(path, f'unsupported basic type {typename}')


def _convert_bool(value, path):
    if isinstance(value, bool):
        return value
    if isinstance(value, int) and value in (0, 1):
        return bool(value)
    raise FieldError(path, f'expected true or false, got {_describe(value)}')


def _convert_float(value, path):
    if isinstance(value, bool):
        raise FieldError(path, f'expected a number, got {_describe(value)}')
    if isinstance(value, (int, float)):
        return float(value)
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            pass
    raise FieldError(path, f'expected a number, got {_describe(value)}')


def _convert_integer(value, typename, path):
    if isinstance(value, float) and value.is_integer():
        value = int(value)
    if isinstance(value, bool) or not isinstance(value, int):
        raise FieldError(path, f'expected an integer ({typename}), got {_describe(value)}')
    low, high = INTEGER_RANGES[typename]
    if not low <= value <= high:
        raise FieldError(path, f'{value} is out of range [{low}, {high}] of {typename}')
    return value


def _char_code(value):
    """bytes / one-character strings as their code, other values unchanged."""
    if isinstance(value, (bytes, str)) and len(value) == 1:
        return ord(value)
    return value


def _convert_char(value, path):
    if isinstance(value, str) and len(value) == 1:
        return value
    if isinstance(value, int) and not isinstance(value, bool) and 0 <= value < 256:
        return chr(value)
    raise FieldError(path, f'expected one character, got {_describe(value)}')


def _describe(value):
    """A short description of a YAML value for error messages."""
    text = repr(value)
    if len(text) > 40:
        text = text[:37] + '...'
    kind = {dict: 'mapping', list: 'list', str: 'string', bool: 'boolean',
            int: 'integer', float: 'number', type(None): 'null'}.get(type(value),
                                                                     type(value).__name__)
    return f'{kind} {text}'

