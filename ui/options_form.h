#pragma once

#include <QCheckBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QLabel>
#include <QSpinBox>
#include <QString>
#include <QWidget>
#include <cmath>
#include <functional>
#include <variant>
#include <vector>

#include "core/util/option_registry.h"

namespace skeltrack::ui {

// Adds one row per field of an engine Options struct's OptionRegistry to a
// form (the same list the CLI's --help shows: name, meaning as tool tip,
// unit, range, default), bound to `options`: editing a row writes the field.
// The registry is the single description of every option.
template <typename Options>
void AddOptionRows(QFormLayout* form, const QString& section,
                   const OptionRegistry<Options>& registry, Options* options) {
  if (!section.isEmpty()) {
    auto* title = new QLabel(QStringLiteral("<b>%1</b>").arg(section));
    form->addRow(title);
  }
  for (const auto& field : registry.fields) {
    const QString name = QString::fromStdString(field.name);
    const QString help =
        QString::fromStdString(field.help) +
        (field.unit.empty()
             ? QString()
             : QStringLiteral(" (%1)").arg(QString::fromStdString(field.unit)));
    QWidget* editor = nullptr;
    if (auto* d = std::get_if<double Options::*>(&field.member)) {
      auto* spin = new QDoubleSpinBox;
      // Tolerances (1e-6 and the like) need more than three decimals to show.
      const double initial = options->*(*d);
      spin->setDecimals(initial != 0.0 && std::abs(initial) < 0.01 ? 9 : 3);
      spin->setRange(field.min, field.max);
      spin->setValue(options->*(*d));
      if (!field.unit.empty())
        spin->setSuffix(QStringLiteral(" ") + QString::fromStdString(field.unit));
      const auto member = *d;
      QObject::connect(spin, qOverload<double>(&QDoubleSpinBox::valueChanged),
                       [options, member](double v) { options->*member = v; });
      editor = spin;
    } else if (auto* i = std::get_if<int Options::*>(&field.member)) {
      auto* spin = new QSpinBox;
      spin->setRange(static_cast<int>(field.min), static_cast<int>(field.max));
      spin->setValue(options->*(*i));
      if (!field.unit.empty())
        spin->setSuffix(QStringLiteral(" ") + QString::fromStdString(field.unit));
      const auto member = *i;
      QObject::connect(spin, qOverload<int>(&QSpinBox::valueChanged),
                       [options, member](int v) { options->*member = v; });
      editor = spin;
    } else if (auto* b = std::get_if<bool Options::*>(&field.member)) {
      auto* check = new QCheckBox;
      check->setChecked(options->*(*b));
      const auto member = *b;
      QObject::connect(check, &QCheckBox::toggled,
                       [options, member](bool v) { options->*member = v; });
      editor = check;
    }
    editor->setToolTip(help);
    editor->setObjectName(name);
    auto* label = new QLabel(name);
    label->setToolTip(help);
    form->addRow(label, editor);
  }
}

// A spin box row for an option that has no registry entry (a CLI flag of
// its own, e.g. calibrate's --min-coverage), bound to `value`.
inline void AddNumberRow(QFormLayout* form, const QString& name, const QString& help,
                         double* value, double min, double max, const QString& unit) {
  auto* spin = new QDoubleSpinBox;
  spin->setDecimals(2);
  spin->setRange(min, max);
  spin->setValue(*value);
  if (!unit.isEmpty()) spin->setSuffix(QStringLiteral(" ") + unit);
  spin->setToolTip(help);
  spin->setObjectName(name);
  QObject::connect(spin, qOverload<double>(&QDoubleSpinBox::valueChanged),
                   [value](double v) { *value = v; });
  auto* label = new QLabel(name);
  label->setToolTip(help);
  form->addRow(label, spin);
}

// The integer form of AddNumberRow.
inline void AddIntRow(QFormLayout* form, const QString& name, const QString& help,
                      int* value, int min, int max) {
  auto* spin = new QSpinBox;
  spin->setRange(min, max);
  spin->setValue(*value);
  spin->setToolTip(help);
  spin->setObjectName(name);
  QObject::connect(spin, qOverload<int>(&QSpinBox::valueChanged),
                   [value](int v) { *value = v; });
  auto* label = new QLabel(name);
  label->setToolTip(help);
  form->addRow(label, spin);
}

}  // namespace skeltrack::ui
