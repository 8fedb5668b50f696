"""``ros2 topic echo --csv``: a message as one line of comma-separated values.

As rosidl_runtime_py.message_to_csv: every field in .msg order, nested
messages and arrays flattened, strings and arrays cut at ``truncate_length``
with ``...``. Like it, a separator goes only after a non-empty text: an empty
first field (an empty sequence or string) adds no column, so the columns after
it shift left by one, as scripts reading the real tool's output expect.
"""
import array


def message_to_csv(msg, *, truncate_length=None, no_arr=False, no_str=False):
    """The CSV line of ``msg`` (no trailing newline)."""
    from lls_ros2cli.yaml_io import _abbreviated_array, fields_and_slot_types
    parts = []
    for name, slot_type in fields_and_slot_types(msg):
        value = getattr(msg, name)
        if no_arr and _is_sequence(value):
            parts.append(_abbreviated_array(value, slot_type))
        else:
            parts.append(_to_text(value, truncate_length, no_arr, no_str))
    return _joined(parts)


def _joined(parts):
    """rosidl_runtime_py's joining: a ',' is added only once the text so far is not empty."""
    text = ''
    for part in parts:
        if text:
            text += ','
        text += part
    return text


def _is_sequence(value):
    return isinstance(value, (list, tuple, array.array)) or type(value).__name__ == 'ndarray'


def _to_text(value, truncate_length, no_arr, no_str):
    if _is_sequence(value):
        items = []
        for index, item in enumerate(value):
            if truncate_length is not None and index >= truncate_length:
                items.append('...')
                break
            items.append(_to_text(item, truncate_length, no_arr, no_str))
        return _joined(items)
    if isinstance(value, (bytes, str)):
        if no_str and isinstance(value, str):
            return f'<string length: <{len(value)}>>'
        if truncate_length is not None and len(value) > truncate_length:
            value = value[:truncate_length] + (b'...' if isinstance(value, bytes) else '...')
        return str(value)
    if hasattr(value, 'get_fields_and_field_types'):
        return message_to_csv(value, truncate_length=truncate_length, no_arr=no_arr,
                              no_str=no_str)
    if type(value).__module__ == 'numpy' and hasattr(value, 'item'):
        value = value.item()
    return str(value)
