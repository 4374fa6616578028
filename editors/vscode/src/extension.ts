// The sot extension: starts `sotc lsp` on stdio for `.sot` files and stops it on deactivation.
import * as vscode from "vscode";
import {
  LanguageClient,
  LanguageClientOptions,
  ServerOptions,
  TransportKind,
} from "vscode-languageclient/node";

let client: LanguageClient | undefined;

export function activate(context: vscode.ExtensionContext): Promise<void> {
  const command = vscode.workspace.getConfiguration("sot").get<string>("server.path", "sotc");
  const serverOptions: ServerOptions = {
    command,
    args: ["lsp"],
    transport: TransportKind.stdio,
  };
  const clientOptions: LanguageClientOptions = {
    documentSelector: [{ scheme: "file", language: "sot" }],
    synchronize: {
      // A changed robot description or trajectory re-checks the pieces that read it.
      fileEvents: vscode.workspace.createFileSystemWatcher("**/*.{urdf,srdf,csv,bvh}"),
    },
  };
  client = new LanguageClient("sot", "sot language server", serverOptions, clientOptions);
  context.subscriptions.push({ dispose: () => client?.stop() });
  return client.start();
}

export function deactivate(): Promise<void> | undefined {
  return client?.stop();
}
