"""``ros2 interface show|list|package``: interface definitions from the ament index.

``show`` prints the .msg/.srv/.action file as written (comments, blank lines,
constants), and below every field of a non-builtin type that type's
definition indented by one tab per level, without its comments (unless
``--all-comments``), as the Jazzy ros2interface does.
"""
import os
import sys

from lls_ros2cli import ament_index

SEPARATORS = ('---',)
INTERFACE_KINDS = ('msg', 'srv', 'action')


def add_arguments(parser):
    """Sub-verbs of ``ros2 interface``."""
    sub = parser.add_subparsers(dest='interface_verb', metavar='Commands', title='Commands')
    sub.required = True
    show = sub.add_parser('show', help='Output the interface definition',
                          description='Output the interface definition')
    group = show.add_mutually_exclusive_group()
    group.add_argument('--all-comments', action='store_true',
                       help='Show all comments, including for nested interface definitions')
    group.add_argument('--no-comments', action='store_true',
                       help='Show no comments or whitespace')
    show.add_argument('type', help="Show an interface definition (e.g. "
                      "'example_interfaces/msg/String'). Passing '-' reads the argument "
                      "from stdin (e.g. 'ros2 topic type /chatter | ros2 interface show -').")
    show.set_defaults(_interface_main=show_main)
    listing = sub.add_parser('list', help='List all interface types available')
    listing.add_argument('-m', '--only-msgs', action='store_true', help='Print out only the messages')
    listing.add_argument('-s', '--only-srvs', action='store_true', help='Print out only the services')
    listing.add_argument('-a', '--only-actions', action='store_true',
                         help='Print out only the actions')
    listing.set_defaults(_interface_main=list_main)
    package = sub.add_parser('package', help='Output a list of available interface types '
                             'within one package')
    package.add_argument('package_name', help='Name of the ROS package')
    package.set_defaults(_interface_main=package_main)


def main(args):
    """Dispatch to the chosen sub-verb."""
    return args._interface_main(args)


def interface_path(identifier):
    """The definition file of ``pkg/msg/Name``, as rosidl_runtime_py finds it."""
    parts = identifier.split('/')
    if len(parts) != 3:
        raise ValueError(f"Invalid name '{identifier}'. Expected three parts separated by '/'")
    if not all(parts) or '..' in parts:
        raise ValueError(f"Invalid name '{identifier}'. Must not contain empty parts or '..'")
    prefix = ament_index.package_prefix(parts[0])
    if prefix is None:
        raise LookupError(f"Unknown package '{parts[0]}'")
    base = os.path.join(prefix, 'share', identifier)
    for candidate in (f'{base}.{parts[1]}', f'{base}.idl'):
        if os.path.exists(candidate):
            return candidate
    raise LookupError(f"Could not find the interface '{base}.idl'")


class DefinitionLine:
    """One line of an interface file, parsed with rosidl_adapter to find nested types."""

    def __init__(self, package, name, text):
        from rosidl_adapter.parser import parse_message_string
        self.text = text
        self.field = None
        self.is_comment = False
        if text.strip() in SEPARATORS:
            return
        spec = parse_message_string(pkg_name=package, msg_name=name, message_string=text)
        self.is_comment = text.lstrip().startswith('#')
        self.field = spec.fields[0] if spec.fields else None

    @property
    def nested_type(self):
        """``pkg/msg/Type`` of a field whose type is a message, else None."""
        if self.field is None or '/' not in str(self.field.type):
            return None
        type_text = str(self.field.type).split('[')[0]
        package, name = type_text.split('/')
        return f'{package}/msg/{name}'

    def without_comment(self):
        """The line's text with a trailing comment removed ('' for comment lines)."""
        if self.is_comment or not self.text.strip():
            return ''
        comments = self.field.annotations.get('comment') if self.field else None
        if comments:
            return self.text[:self.text.find(comments[0]) - 1].strip().rstrip('#').strip()
        return self.text


def definition_lines(identifier):
    """The DefinitionLines of ``identifier``'s file (ValueError, LookupError: as rosidl_runtime_py's)."""
    path = interface_path(identifier)      # checks the name's three parts first
    package, _, name = identifier.split('/')
    with open(path, encoding='utf-8') as handle:
        return [DefinitionLine(package, name, line.rstrip()) for line in handle]


def render(identifier, show_comments=True, nested_comments=False, indent=0):
    """The text lines ``ros2 interface show`` prints for ``identifier``."""
    out = []
    for line in definition_lines(identifier):
        text = line.text if show_comments else line.without_comment()
        if text or show_comments:
            out.append(('\t' * indent + text) if text else '')
        if line.nested_type:
            out.extend(render(line.nested_type, nested_comments, nested_comments, indent + 1))
    return out


def show_main(args):
    """``ros2 interface show <pkg/msg/Type>``."""
    identifier = args.type
    if identifier == '-':
        identifier = sys.stdin.readline().strip()
    try:
        lines = render(identifier, show_comments=not args.no_comments,
                       nested_comments=args.all_comments)
    except (ValueError, LookupError) as error:
        return str(error)
    print('\n'.join(lines))
    return 0


def package_interfaces(package):
    """``['msg/Foo', 'srv/Bar', ...]`` registered by ``package`` (sorted)."""
    content = ament_index.read_resource('rosidl_interfaces', package) or ''
    names = set()
    for entry in content.splitlines():
        stem = entry.rsplit('.', 1)[0]
        if '/' in stem and stem.split('/')[0] in INTERFACE_KINDS and '_' not in stem.split('/')[-1][:1]:
            names.add(stem)
    return sorted(names)


def list_main(args):
    """``ros2 interface list``: Messages / Services / Actions sections."""
    selected = [kind for kind, flag in (('msg', args.only_msgs), ('srv', args.only_srvs),
                                         ('action', args.only_actions)) if flag]
    kinds = selected or list(INTERFACE_KINDS)
    titles = {'msg': 'Messages:', 'srv': 'Services:', 'action': 'Actions:'}
    for kind in kinds:
        print(titles[kind])
        for package in ament_index.resource_names('rosidl_interfaces'):
            for entry in package_interfaces(package):
                if entry.startswith(kind + '/'):
                    print(f'    {package}/{entry}')
    return 0


def package_main(args):
    """``ros2 interface package <pkg>``."""
    if ament_index.package_prefix(args.package_name) is None:
        return f"Unknown package '{args.package_name}'"
    for entry in package_interfaces(args.package_name):
        print(f'{args.package_name}/{entry}')
    return 0
