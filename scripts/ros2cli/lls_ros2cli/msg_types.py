"""Message type names (``pkg/msg/Type``) <-> Python message classes."""
import importlib


def split_type_name(type_name):
    """``('pkg', 'msg', 'Type')`` from ``pkg/msg/Type`` or ``pkg/Type``; ValueError if neither."""
    parts = type_name.split('/')
    if len(parts) == 2:
        parts = [parts[0], 'msg', parts[1]]
    if len(parts) != 3 or not all(parts):
        raise ValueError(f"Invalid type name '{type_name}'")
    return tuple(parts)


def message_class(type_name):
    """The class of ``pkg/msg/Type``; RuntimeError('The passed message type is invalid')."""
    try:
        package, namespace, name = split_type_name(type_name)
        module = importlib.import_module(f'{package}.{namespace}')
        cls = getattr(module, name)
    except (AttributeError, ModuleNotFoundError, ValueError):
        raise RuntimeError('The passed message type is invalid') from None
    if not hasattr(cls, 'get_fields_and_field_types'):
        raise RuntimeError('The passed message type is invalid')
    return cls


def class_of_namespaced_type(namespaced_type):
    """The class of a ``rosidl_parser.definition.NamespacedType`` (a nested field type)."""
    module = importlib.import_module('.'.join(namespaced_type.namespaces))
    return getattr(module, namespaced_type.name)


def type_name_of(message_or_class):
    """``pkg/msg/Type`` of a message instance or class."""
    cls = message_or_class if isinstance(message_or_class, type) else type(message_or_class)
    package, namespace = cls.__module__.split('.')[:2]
    return f'{package}/{namespace}/{cls.__name__}'
