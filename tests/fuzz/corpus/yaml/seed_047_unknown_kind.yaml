kind: bearng
name: tfx_unknown_kind
