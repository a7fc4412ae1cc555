import { describe, expect, it } from "vitest";
import { escapeHtml, matchRoute, pageTitle, route, type Page } from "./router";

const page: Page = { mount: () => () => {} };
const routes = [route("/capture", async () => page), route("/history/:athlete_id", async () => page), route("/throws/:throw_id", async () => page)];

describe("matchRoute", () => {
  it("matches paths with and without a trailing slash and decodes parameters", () => {
    expect(matchRoute(routes, "/capture")?.params).toEqual({});
    expect(matchRoute(routes, "/capture/")?.params).toEqual({});
    expect(matchRoute(routes, "/history/42")?.params).toEqual({ athlete_id: "42" });
    expect(matchRoute(routes, "/throws/a%20b")?.params).toEqual({ throw_id: "a b" });
  });
  it("does not match a longer or different path", () => {
    expect(matchRoute(routes, "/history/42/extra")).toBeNull();
    expect(matchRoute(routes, "/capturex")).toBeNull();
  });
});

it("escapeHtml neutralises markup", () => {
  expect(escapeHtml(`<img src=x onerror="a">&'`)).toBe("&#60;img src=x onerror=&#34;a&#34;&#62;&#38;&#39;");
});

it("pageTitle puts the page's heading before the app name", () => {
  expect(pageTitle("Throw of  Ana\n Atleta")).toBe("Throw of Ana Atleta · MOLADIS");
  expect(pageTitle("")).toBe("MOLADIS");
  expect(pageTitle(null)).toBe("MOLADIS");
});
