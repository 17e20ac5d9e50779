name: "a\x01b"
flights:
  - {group: "cruise\nfast", scenario: cruise}
  - {group: a|b, scenario: turn}
variants:
  "v\tw": {}
