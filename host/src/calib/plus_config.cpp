#include "calib/plus_config.hpp"
#include "calib/text.hpp"

#include <tinyxml2.h>

#include <Eigen/LU>
#include <cmath>
#include <cstdio>
#include <map>
#include <utility>

namespace sonoservo::host::calib {

namespace {

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const auto lower = [](char c) {
      return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
    };
    if (lower(a[i]) != lower(b[i])) return false;
  }
  return true;
}

// The first element named `name` in a depth-first, document-order walk from e (e included).
tinyxml2::XMLElement* find_element(tinyxml2::XMLElement* e, const char* name) {
  if (e == nullptr) return nullptr;
  if (iequals(e->Name(), name)) return e;
  for (tinyxml2::XMLElement* c = e->FirstChildElement(); c != nullptr;
       c = c->NextSiblingElement()) {
    if (tinyxml2::XMLElement* found = find_element(c, name)) return found;
  }
  return nullptr;
}

std::string matrix_text(const Eigen::Matrix4d& m) {
  std::string s;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      if (r > 0 || c > 0) s += c == 0 ? "  " : " ";
      s += format_exact(m(r, c));
    }
  }
  return s;
}

bool parse_matrix(std::string_view text, Eigen::Matrix4d& m, std::string& why) {
  std::vector<double> v;
  std::size_t i = 0;
  const auto space = [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; };
  while (i < text.size() && v.size() <= 16) {
    while (i < text.size() && space(text[i])) ++i;
    if (i == text.size()) break;
    std::size_t j = i;
    while (j < text.size() && !space(text[j])) ++j;
    double x = 0.0;
    if (!parse_number(text.substr(i, j - i), x)) {
      why = "Matrix: '" + std::string(text.substr(i, j - i)) + "' is not a number";
      return false;
    }
    v.push_back(x);
    i = j;
  }
  if (v.size() != 16) {
    why = "Matrix: expected 16 numbers, got " + (v.size() > 16 ? "more" : std::to_string(v.size()));
    return false;
  }
  m = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(v.data());
  return true;
}

// Splits m into a rotation, a translation and a per-column scale (see the header). `is_scaled`
// is false when the scale is 1 within the tolerance and det > 0.
bool decompose(const Eigen::Matrix4d& m, Iso3& rigid, Eigen::Vector3d& scale, bool& is_scaled,
               std::string& why) {
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      if (!std::isfinite(m(r, c))) {
        why = "Matrix: non-finite entry at row " + std::to_string(r + 1) + ", column " +
              std::to_string(c + 1);
        return false;
      }
    }
  }
  const Eigen::RowVector4d last = m.row(3);
  if ((last - Eigen::RowVector4d(0.0, 0.0, 0.0, 1.0)).cwiseAbs().maxCoeff() > kPlusRigidTolerance) {
    why = "Matrix: the last row is (" + sig_digits(6, last(0)) + " " + sig_digits(6, last(1)) +
          " " + sig_digits(6, last(2)) + " " + sig_digits(6, last(3)) + "), expected (0 0 0 1)";
    return false;
  }
  const Eigen::Matrix3d a = m.topLeftCorner<3, 3>();
  scale = a.colwise().norm().transpose();
  for (int i = 0; i < 3; ++i) {
    if (!(scale(i) > 1e-12)) {
      why = "Matrix: column " + std::to_string(i + 1) + " of the 3x3 part is zero";
      return false;
    }
  }
  Eigen::Matrix3d r = a * scale.cwiseInverse().asDiagonal();
  if (r.determinant() < 0.0) {
    scale.z() = -scale.z();
    r.col(2) = -r.col(2);
  }
  const double dev = (r.transpose() * r - Eigen::Matrix3d::Identity()).norm();
  is_scaled = (scale - Eigen::Vector3d::Ones()).cwiseAbs().maxCoeff() > kPlusRigidTolerance;
  if (dev > kPlusRigidTolerance) {
    why = is_scaled ? "Matrix: the 3x3 part is neither a rotation nor a rotation times a scale "
                      "(after removing the column scale (" +
                          sig_digits(6, scale.x()) + ", " + sig_digits(6, scale.y()) + ", " +
                          sig_digits(6, scale.z()) + "), |R^T R - I| = " + sig_digits(2, dev) + ")"
                    : "Matrix: the rotation part is not orthonormal (|R^T R - I| = " +
                          sig_digits(2, dev) + ")";
    return false;
  }
  rigid = make_iso(nearest_rotation(r), m.topRightCorner<3, 1>());
  return true;
}

struct ReadTransform {
  Transform t;
  Eigen::Matrix4d matrix = Eigen::Matrix4d::Identity();
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  bool is_scaled = false;
};

bool read_element(const tinyxml2::XMLElement* e, ReadTransform& out, std::string& why) {
  const char* from = e->Attribute("From");
  const char* to = e->Attribute("To");
  const char* matrix = e->Attribute("Matrix");
  if (from == nullptr || to == nullptr) {
    why = std::string("Transform: missing the ") + (from == nullptr ? "From" : "To") + " attribute";
    return false;
  }
  out.t.from = from;
  out.t.to = to;
  for (const std::string* n : {&out.t.from, &out.t.to}) {
    if (!is_frame_name(*n)) {
      why = "Transform: '" + *n +
            "' is not a PLUS-style frame name (a letter, then letters, digits or '_')";
      return false;
    }
  }
  const std::string name = out.t.from + "->" + out.t.to;
  if (out.t.from == out.t.to) {
    why = "Transform " + name + ": From and To are the same frame";
    return false;
  }
  if (matrix == nullptr) {
    why = "Transform " + name + ": missing the Matrix attribute";
    return false;
  }
  if (!parse_matrix(matrix, out.matrix, why) ||
      !decompose(out.matrix, out.t.to_from, out.scale, out.is_scaled, why)) {
    why = "Transform " + name + ": " + why;
    return false;
  }
  if (const char* err = e->Attribute("Error")) {
    if (!parse_number(err, out.t.error_mm) || !std::isfinite(out.t.error_mm)) {
      why = "Transform " + name + ": Error: '" + err + "' is not a number";
      return false;
    }
    if (out.t.error_mm < 0.0) out.t.error_mm = std::numeric_limits<double>::quiet_NaN();
  }
  if (const char* date = e->Attribute("Date")) out.t.date = date;
  if (const char* valid = e->Attribute("Valid")) out.t.valid = !iequals(valid, "false");
  return true;
}

void write_element(tinyxml2::XMLElement* e, const std::string& from, const std::string& to,
                   const Eigen::Matrix4d& m, double error_mm, const std::string& date, bool valid) {
  e->SetAttribute("From", from.c_str());
  e->SetAttribute("To", to.c_str());
  e->SetAttribute("Matrix", matrix_text(m).c_str());
  if (std::isnan(error_mm)) {
    e->DeleteAttribute("Error");
  } else {
    e->SetAttribute("Error", format_exact(error_mm).c_str());
  }
  if (date.empty()) {
    e->DeleteAttribute("Date");
  } else {
    e->SetAttribute("Date", date.c_str());
  }
  if (valid) {
    e->DeleteAttribute("Valid");
  } else {
    e->SetAttribute("Valid", "FALSE");
  }
}

// Rewrites the first Transform element between from and to (either direction), removes later
// ones, or appends a new element.
void upsert(tinyxml2::XMLDocument& doc, tinyxml2::XMLElement* defs, const std::string& from,
            const std::string& to, const Eigen::Matrix4d& m, double error_mm,
            const std::string& date, bool valid) {
  tinyxml2::XMLElement* first = nullptr;
  std::vector<tinyxml2::XMLElement*> duplicates;
  for (tinyxml2::XMLElement* c = defs->FirstChildElement(); c != nullptr;
       c = c->NextSiblingElement()) {
    if (!iequals(c->Name(), "Transform")) continue;
    const char* f = c->Attribute("From");
    const char* t = c->Attribute("To");
    if (f == nullptr || t == nullptr) continue;
    if ((from == f && to == t) || (from == t && to == f)) {
      if (first == nullptr) {
        first = c;
      } else {
        duplicates.push_back(c);
      }
    }
  }
  for (tinyxml2::XMLElement* d : duplicates) defs->DeleteChild(d);
  if (first == nullptr) {
    first = doc.NewElement("Transform");
    defs->InsertEndChild(first);
  }
  write_element(first, from, to, m, error_mm, date, valid);
}

void write_all(tinyxml2::XMLDocument& doc, tinyxml2::XMLElement* defs, const FrameGraph& graph,
               const std::vector<ScaledTransform>& scaled) {
  for (const Transform& t : graph.transforms()) {
    upsert(doc, defs, t.from, t.to, t.to_from.matrix(), t.error_mm, t.date, t.valid);
  }
  for (const ScaledTransform& s : scaled) {
    upsert(doc, defs, s.from, s.to, s.matrix, s.error_mm, s.date, s.valid);
  }
}

std::string print(const tinyxml2::XMLDocument& doc) {
  tinyxml2::XMLPrinter printer;
  doc.Print(&printer);
  return printer.CStr();
}

std::string parse_error(const tinyxml2::XMLDocument& doc, const std::string& file) {
  // ErrorStr() is "Error=NAME ErrorID=N (0xN) Line number=L: detail"; keep the detail.
  std::string detail = doc.ErrorStr();
  const std::size_t colon = detail.find(": ", detail.find("Line number="));
  detail = colon == std::string::npos ? std::string() : detail.substr(colon + 2);
  std::string what;
  switch (doc.ErrorID()) {
    case tinyxml2::XML_ERROR_EMPTY_DOCUMENT:
      what = "the document is empty";
      break;
    case tinyxml2::XML_ERROR_MISMATCHED_ELEMENT:
      what = "an element is not closed, or closed by the wrong tag";
      break;
    case tinyxml2::XML_ERROR_PARSING_ATTRIBUTE:
      what = "an attribute is malformed";
      break;
    default:
      what = doc.ErrorName();
      break;
  }
  // Built with += : GCC 12 gives a false -Wrestrict on ":" + std::to_string(...) here.
  std::string out = file;
  if (doc.ErrorLineNum() > 0) {
    out += ':';
    out += std::to_string(doc.ErrorLineNum());
  }
  out += ": malformed XML: ";
  out += what;
  if (!detail.empty()) out += " (" + detail + ")";
  return out;
}

}  // namespace

bool from_plus_xml(std::string_view xml, std::string_view file_name, FrameGraph& out,
                   std::string& error, std::vector<ScaledTransform>* scaled) {
  const std::string file = file_name.empty() ? std::string("(xml)") : std::string(file_name);
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.data(), xml.size()) != tinyxml2::XML_SUCCESS) {
    error = parse_error(doc, file);
    return false;
  }
  tinyxml2::XMLElement* root = doc.RootElement();
  if (root == nullptr) {
    error = file + ": no XML element found";
    return false;
  }
  const tinyxml2::XMLElement* defs = find_element(root, "CoordinateDefinitions");
  if (defs == nullptr) {
    error = file + ":" + std::to_string(root->GetLineNum()) +
            ": no CoordinateDefinitions element under <" + root->Name() + ">";
    return false;
  }
  FrameGraph g = out;
  std::vector<ScaledTransform> s;
  std::map<std::pair<std::string, std::string>, int> seen;  // frame pair -> line
  for (const tinyxml2::XMLElement* e = defs->FirstChildElement(); e != nullptr;
       e = e->NextSiblingElement()) {
    if (!iequals(e->Name(), "Transform")) continue;
    const std::string at = file + ":" + std::to_string(e->GetLineNum()) + ": ";
    ReadTransform rt;
    std::string why;
    if (!read_element(e, rt, why)) {
      error = at + why;
      return false;
    }
    const std::string what = at + "Transform " + rt.t.from + "->" + rt.t.to + ": ";
    const auto [it, fresh] = seen.emplace(std::minmax(rt.t.from, rt.t.to), e->GetLineNum());
    if (!fresh) {
      error = what + "a transform between these frames is already given at line " +
              std::to_string(it->second);
      return false;
    }
    if (rt.is_scaled || rt.scale.z() < 0.0) {
      if (scaled == nullptr) {
        error = what + "the matrix is not rigid, it carries a scale (" +
                sig_digits(6, rt.scale.x()) + ", " + sig_digits(6, rt.scale.y()) + ", " +
                sig_digits(6, rt.scale.z()) +
                ") (e.g. mm/pixel of an image-to-probe calibration); the caller must accept "
                "scaled transforms to read it";
        return false;
      }
      ScaledTransform st;
      st.from = rt.t.from;
      st.to = rt.t.to;
      st.matrix = rt.matrix;
      st.rigid = rt.t.to_from;
      st.scale = rt.scale;
      st.error_mm = rt.t.error_mm;
      st.date = rt.t.date;
      st.valid = rt.t.valid;
      st.line = e->GetLineNum();
      s.push_back(std::move(st));
      continue;
    }
    if (!g.set(std::move(rt.t), why)) {
      error = at + why;
      return false;
    }
  }
  out = std::move(g);
  if (scaled != nullptr) *scaled = std::move(s);
  return true;
}

std::string to_plus_xml(const FrameGraph& graph, const std::vector<ScaledTransform>& scaled) {
  tinyxml2::XMLDocument doc;
  doc.InsertEndChild(doc.NewDeclaration());
  tinyxml2::XMLElement* root = doc.NewElement("PlusConfiguration");
  root->SetAttribute("version", "2.1");
  doc.InsertEndChild(root);
  tinyxml2::XMLElement* defs = doc.NewElement("CoordinateDefinitions");
  root->InsertEndChild(defs);
  write_all(doc, defs, graph, scaled);
  return print(doc);
}

PlusMerge merge_plus_xml(std::string_view existing_xml, std::string_view file_name,
                         const FrameGraph& graph, const std::vector<ScaledTransform>& scaled) {
  PlusMerge res;
  const std::string file = file_name.empty() ? std::string("(xml)") : std::string(file_name);
  tinyxml2::XMLDocument doc;
  if (doc.Parse(existing_xml.data(), existing_xml.size()) != tinyxml2::XML_SUCCESS) {
    res.error = parse_error(doc, file);
    return res;
  }
  tinyxml2::XMLElement* root = doc.RootElement();
  if (root == nullptr) {
    res.error = file + ": no XML element found";
    return res;
  }
  tinyxml2::XMLElement* defs = find_element(root, "CoordinateDefinitions");
  if (defs == nullptr) {
    defs = doc.NewElement("CoordinateDefinitions");
    root->InsertEndChild(defs);
  }
  write_all(doc, defs, graph, scaled);
  res.xml = print(doc);
  res.ok = true;
  return res;
}

}  // namespace sonoservo::host::calib
