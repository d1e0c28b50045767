"""Generated model code. DO NOT EDIT: regenerate with `geoflap derive`.

Source: derivations/*.py, sha256 895a6aa504d42501fefafbf39aeb5b65d74397ad776a71a3acb86c4015f37aa9
"""

SOURCE_SHA256 = '895a6aa504d42501fefafbf39aeb5b65d74397ad776a71a3acb86c4015f37aa9'

#: (model, frame) -> module name in this package
MODULES = {
    ('flapper4', 'middle'): 'flapper4_middle',
    ('flapper4', 'middle-se2'): 'flapper4_middle_se2',
    ('flapper4', 'link3'): 'flapper4_link3',
    ('chain3', 'middle'): 'chain3_middle',
}
