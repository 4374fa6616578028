-- Headless check that Neovim's built-in LSP client gets a piece's diagnostics from `sotc lsp`.
-- Run by compiler/cli/tests/lsp_neovim.rs as
--   SOT_NVIM_SOTC=<sotc> SOT_NVIM_PIECE=<piece.sot> SOT_NVIM_OUT=<out.txt> \
--   nvim --headless --clean -c "luafile editors/neovim/diagnostics_check.lua"
-- It writes one line per diagnostic, `line:column:code:message`, to SOT_NVIM_OUT, or a line
-- starting with `timeout` when none came. It uses only the API of Neovim 0.7 (Debian 12's).
local sotc = os.getenv("SOT_NVIM_SOTC")
local piece = os.getenv("SOT_NVIM_PIECE")
local out = os.getenv("SOT_NVIM_OUT")

vim.cmd("edit " .. vim.fn.fnameescape(piece))
local buffer = vim.api.nvim_get_current_buf()
local client = vim.lsp.start_client({
  name = "sotc",
  cmd = { sotc, "lsp" },
  root_dir = vim.fn.fnamemodify(piece, ":p:h"),
})
vim.lsp.buf_attach_client(buffer, client)

local arrived = vim.wait(30000, function()
  return #vim.diagnostic.get(buffer) > 0
end, 50)

local lines = {}
if not arrived then
  table.insert(lines, "timeout: no diagnostics")
end
for _, diagnostic in ipairs(vim.diagnostic.get(buffer)) do
  local message = diagnostic.message:gsub("\n", " | ")
  table.insert(lines, string.format("%d:%d:%s:%s", diagnostic.lnum, diagnostic.col,
    tostring(diagnostic.code or (diagnostic.user_data and diagnostic.user_data.lsp
      and diagnostic.user_data.lsp.code) or ""), message))
end
vim.fn.writefile(lines, out)
vim.lsp.stop_client(client)
vim.cmd("qall!")
