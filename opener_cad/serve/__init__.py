"""``opener-cad serve``: the live design page, on a warm kernel (docs/serve.md).

A local web server (aiohttp) and one page. While a slider moves, the page gets the closed forms of
the design (the same code as ``opener-cad map``, ``forces`` and the closed-form rules); when it
stops, the exact build runs in a kernel process that imported CadQuery and OCP once, at start, and
the page gets every rule's verdict, the furrow widths of the mesh and the glTF model.

- :mod:`.inputs`: the values the page and the API send, read as the CLI reads them;
- :mod:`.live`: the closed forms of one design and the feasible-region map through it;
- :mod:`.study`: the response surfaces of a fitted study at a design;
- :mod:`.kernel`: the kernel process (warm imports, a helper on the second core, builds that a
  newer request supersedes) and the live build itself;
- :mod:`.builds`: the server's side of the kernel process (one build at a time, results cached);
- :mod:`.files`: where Save and Build may write, and the downloads of a build folder;
- :mod:`.app`: the web application (routes, the page's WebSocket, the watched design file);
- ``web/``: the page (HTML, CSS, JavaScript) and ``web/vendor/``, the JavaScript libraries
  copied from the npm registry's packages at packaging time (``tools/web_assets.py``).

Nothing here prints: the command (opener_cad/cli/serve.py) prints the address and the warnings.
"""
